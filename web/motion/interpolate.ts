// Samples a 10 fps DanceMotion at any time, smoothly, for display at the screen's rate.
//
// Uniform Catmull-Rom on joint positions, then bone-length re-normalization along the
// tree. The frames are evenly spaced in time, so the uniform spline is C1 in time:
// velocity is continuous at frame boundaries (no 10 Hz pulsing). A centripetal spline
// would re-space its knots by distance, which avoids overshoot on uneven data but makes
// the speed jump at every frame. Re-normalization keeps limbs from shrinking mid-swing
// (a chord is shorter than the arc) and reproduces each frame exactly at its time.
import type { DanceMotion, Seconds, SkeletonDefinition } from './types.ts';

/** Joint indices, parents before children (the root first). */
export function jointOrder(parents: readonly number[]): Int32Array {
  const order: number[] = [];
  for (let j = 0; j < parents.length; j++) if (parents[j] < 0) order.push(j);
  for (let i = 0; i < order.length; i++) {
    for (let j = 0; j < parents.length; j++) if (parents[j] === order[i]) order.push(j);
  }
  if (order.length !== parents.length) {
    throw new Error(`skeleton parents do not form a tree: ${order.length} of ${parents.length} joints reachable from a root`);
  }
  return Int32Array.from(order);
}

export class MotionSampler {
  readonly jointCount: number;
  private readonly parents: Int32Array;
  private readonly order: Int32Array;
  /** Raw spline values before re-normalization, (joints × 3). */
  private readonly spline: Float32Array;

  constructor(skeleton: SkeletonDefinition) {
    this.jointCount = skeleton.jointNames.length;
    this.parents = Int32Array.from(skeleton.parents);
    this.order = jointOrder(skeleton.parents);
    this.spline = new Float32Array(this.jointCount * 3);
  }

  /** Time of the last frame available now, seconds (-1 frame's time when there is none). */
  static lastFrameTime(motion: DanceMotion): Seconds {
    return (motion.frameCount - 1) / motion.fps;
  }

  /**
   * Writes the pose at `timeSeconds` (song clock) into `out` (joints × 3, metres).
   * Before the first frame it holds frame 0, past the last available one it holds that.
   * Returns false (and leaves `out` alone) when the motion has no frame yet.
   */
  sample(motion: DanceMotion, timeSeconds: Seconds, out: Float32Array): boolean {
    const frames = motion.frameCount;
    if (frames <= 0) return false;
    const stride = this.jointCount * 3;
    const positions = motion.positions;
    const x = Math.min(Math.max(timeSeconds * motion.fps, 0), frames - 1);
    const k = Math.min(Math.floor(x), frames - 1);
    const u = x - k;
    if (u === 0) {
      const o = k * stride;
      for (let i = 0; i < stride; i++) out[i] = positions[o + i]; // no subarray view: no allocation
      return true;
    }
    const o0 = Math.max(k - 1, 0) * stride;
    const o1 = k * stride;
    const o2 = Math.min(k + 1, frames - 1) * stride;
    const o3 = Math.min(k + 2, frames - 1) * stride;
    const u2 = u * u;
    const u3 = u2 * u;
    // Catmull-Rom basis weights for p0..p3.
    const w0 = 0.5 * (-u3 + 2 * u2 - u);
    const w1 = 0.5 * (3 * u3 - 5 * u2 + 2);
    const w2 = 0.5 * (-3 * u3 + 4 * u2 + u);
    const w3 = 0.5 * (u3 - u2);
    const spline = this.spline;
    for (let i = 0; i < stride; i++) {
      spline[i] = w0 * positions[o0 + i] + w1 * positions[o1 + i] + w2 * positions[o2 + i] + w3 * positions[o3 + i];
    }
    const order = this.order;
    const parents = this.parents;
    for (let n = 0; n < order.length; n++) {
      const j = order[n];
      const p = parents[j];
      const a = j * 3;
      if (p < 0) {
        out[a] = spline[a]; out[a + 1] = spline[a + 1]; out[a + 2] = spline[a + 2];
        continue;
      }
      const b = p * 3;
      const length = (1 - u) * distance(positions, o1 + a, o1 + b) + u * distance(positions, o2 + a, o2 + b);
      let dx = spline[a] - spline[b];
      let dy = spline[a + 1] - spline[b + 1];
      let dz = spline[a + 2] - spline[b + 2];
      const d = Math.sqrt(dx * dx + dy * dy + dz * dz);
      if (d > 1e-9) {
        const s = length / d;
        dx *= s; dy *= s; dz *= s;
      }
      out[a] = out[b] + dx; out[a + 1] = out[b + 1] + dy; out[a + 2] = out[b + 2] + dz;
    }
    return true;
  }
}

function distance(v: Float32Array, a: number, b: number): number {
  const dx = v[a] - v[b];
  const dy = v[a + 1] - v[b + 1];
  const dz = v[a + 2] - v[b + 2];
  return Math.sqrt(dx * dx + dy * dy + dz * dz);
}
