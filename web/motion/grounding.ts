// The floor is y = 0 and the dancer stands on it. The trajectory network's vertical root
// displacements, summed over a song, drift (−1.8 m after 3 minutes with the networks of
// December 2026), so the engine does not use them for height: every frame is lifted or
// lowered so that its lowest foot point (heels, toes) touches y = 0 (eased in over a few
// frames where windows join). That is a property of each frame's own pose, so it streams
// window by window and cannot drift. Python twins: bench/reference_generate.py and
// models/danceanyway/eval/generate.py with eval/floor.py, held equal by tests.
import type { SkeletonDefinition } from './types.ts';

/** The foot points: the lowest of them is where the dancer meets the floor. */
export const FOOT_POINTS = ['left_heel', 'left_toe', 'right_heel', 'right_toe'] as const;

/** Indices of FOOT_POINTS in `skeleton`; a clear error when the skeleton lacks one. */
export function footPointIndices(skeleton: Pick<SkeletonDefinition, 'jointNames'>): number[] {
  const feet = FOOT_POINTS.map((name) => skeleton.jointNames.indexOf(name));
  const missing = FOOT_POINTS.filter((_, i) => feet[i] < 0);
  if (missing.length) throw new Error(`The skeleton has no ${missing.join(', ')} joint(s): the dancer's feet cannot be put on the floor.`);
  return feet;
}

/**
 * Frames over which a window's first new frame eases onto the floor. The networks' poses
 * jump where windows join (the lowest foot's height under the root changes by 2.1 cm,
 * median, at a join, against 0.36 cm between other frames), and grounding at once would
 * turn that into a 2 cm hop of the whole body every 5 s; spread over these frames the
 * body moves smoothly and the feet are off the floor by a shrinking part of it.
 */
export const JOIN_EASE_FRAMES = 5;

/**
 * Shifts frames [start, start + count) of `positions` (frames × joints × 3) vertically so
 * each frame's lowest foot point is at y = 0. With `easeJoin` (a window's new frames,
 * continuing a root path that stood on the floor) the shift s_0 that the first frame
 * needs is eased in: frame start + i gets its own shift − s_0 · (1 − (i + 1)/(E + 1)) for
 * i < E = JOIN_EASE_FRAMES. Returns the last frame's shift (metres added to every y),
 * so the caller can keep its root path on the same footing.
 */
export function groundFrames(
  positions: Float32Array, start: number, count: number, jointCount: number, feet: readonly number[], easeJoin: boolean,
): number {
  const stride = jointCount * 3;
  let shift = 0;
  let joinShift = 0;
  for (let i = 0; i < count; i++) {
    const base = (start + i) * stride;
    let lowest = Infinity;
    for (const j of feet) lowest = Math.min(lowest, positions[base + j * 3 + 1]);
    shift = -lowest;
    if (easeJoin && i === 0) joinShift = shift;
    if (easeJoin && i < JOIN_EASE_FRAMES) shift -= joinShift * (1 - (i + 1) / (JOIN_EASE_FRAMES + 1));
    for (let j = 0; j < jointCount; j++) positions[base + j * 3 + 1] += shift;
  }
  return shift;
}

/** A foot point is fully in contact below these (weights ramp to 0 at twice them). */
const CONTACT_FULL_METRES = 0.015;
const CONTACT_FULL_METRES_PER_SECOND = 0.15;

/** How much a foot point carries the body over one step, in [0, 1]: low and slow = 1. */
export function contactWeight(heightMetres: number, speedMetresPerSecond: number): number {
  const low = Math.min(Math.max((2 * CONTACT_FULL_METRES - heightMetres) / CONTACT_FULL_METRES, 0), 1);
  const slow = Math.min(Math.max((2 * CONTACT_FULL_METRES_PER_SECOND - speedMetresPerSecond) / CONTACT_FULL_METRES_PER_SECOND, 0), 1);
  return low * slow;
}

/**
 * Feet in contact do not slide: over each step f−1 → f, the foot points that are low and
 * slow (contactWeight) would move by d_p = root step + their own step relative to the
 * root; the root's horizontal step gets c = −Σ w_p d_p / max(Σ w_p, ½), which holds a
 * single planted point still (a half-weighted one too: a foot slowing into contact) and
 * leaves swinging feet, and travel by stepping, alone. (Measured on a 3-minute song:
 * with the first networks planted feet crept at 0.09 m/s instead of 0.16, the data's
 * 0.10; with the livelier cpu-lively set and max(Σ w_p, 1) at 0.104, with ½ at 0.077.)
 * Frames [start, start + count) of `positions` (already grounded) are shifted by the
 * corrections summed from `start`; frame 0 has no step. `rootStepX/Z(f)`: the network's
 * root step into frame f. Returns the summed correction (x, z), to carry into the root path.
 */
/**
 * One step's correction c = −Σ w_p d_p / max(Σ w_p, ½) (see holdStance) between the frames
 * at offsets `a` (f − 1) and `b` (f) of `positions`, the root's own step being (stepX, stepZ).
 */
export function stanceStep(
  positions: Float32Array, a: number, b: number, rootJoint: number, feet: readonly number[], stepX: number, stepZ: number, fps: number,
): [number, number] {
  let weight = 0;
  let cx = 0;
  let cz = 0;
  const r = rootJoint * 3;
  for (const j of feet) {
    const dx = stepX + (positions[b + j * 3] - positions[b + r]) - (positions[a + j * 3] - positions[a + r]);
    const dz = stepZ + (positions[b + j * 3 + 2] - positions[b + r + 2]) - (positions[a + j * 3 + 2] - positions[a + r + 2]);
    const w = contactWeight(Math.max(positions[a + j * 3 + 1], positions[b + j * 3 + 1]), Math.hypot(dx, dz) * fps);
    weight += w;
    cx += w * dx;
    cz += w * dz;
  }
  const scale = -1 / Math.max(weight, 0.5);
  return [scale * cx, scale * cz];
}

export function holdStance(
  positions: Float32Array, start: number, count: number, jointCount: number, rootJoint: number, feet: readonly number[],
  rootStepX: (f: number) => number, rootStepZ: (f: number) => number, fps: number,
): [number, number] {
  const stride = jointCount * 3;
  let sumX = 0;
  let sumZ = 0;
  for (let f = Math.max(start, 1); f < start + count; f++) {
    const a = (f - 1) * stride;
    const b = f * stride;
    // The previous frame is final (corrected); this frame's step is measured root-relative.
    const [cx, cz] = stanceStep(positions, a, b, rootJoint, feet, rootStepX(f), rootStepZ(f), fps);
    sumX += cx;
    sumZ += cz;
    for (let j = 0; j < jointCount; j++) {
      positions[b + j * 3] += sumX;
      positions[b + j * 3 + 2] += sumZ;
    }
  }
  return [sumX, sumZ];
}
