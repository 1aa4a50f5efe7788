// Feet and floor of a dance: how close the lowest foot stays to the floor (y = 0), whether
// it drifts over the song, and how much feet slide while on the floor. The same measures
// as the evaluation's models/danceanyway/eval/floor.py (tests and `npm run bench` read this).
import { footPointIndices } from './grounding.ts';
import type { DanceMotion } from './types.ts';

export interface FloorMetricsOptions {
  /** A frame is "on the floor" when its lowest foot is within this of y = 0, metres. */
  readonly nearMetres?: number;
  /** Drift is judged on the mean of every whole stretch this long, seconds. */
  readonly blockSeconds?: number;
  /** A foot point is in contact over a step when it is this low on both frames, metres. */
  readonly contactMetres?: number;
  /** …and, for `contactSlidingMetresPerSecond`, slower than this (m/s). */
  readonly contactSpeedMetresPerSecond?: number;
}

export interface FloorMetrics {
  readonly frames: number;
  /** Share of frames whose lowest foot is within `nearMetres` of the floor. */
  readonly nearFloorShare: number;
  /** Mean lowest-foot height of each whole block, metres. */
  readonly blockMeansMetres: readonly number[];
  /** The block mean farthest from 0, signed, metres. */
  readonly worstBlockMeanMetres: number;
  readonly lowestMinMetres: number;
  readonly lowestMaxMetres: number;
  /** Mean horizontal speed of foot points low on both frames of a step (m/s). */
  readonly slidingMetresPerSecond: number;
  /** The same over points that are also slow: the creep of planted feet (m/s). */
  readonly contactSlidingMetresPerSecond: number;
  /** Share of (foot point, step) pairs that are low on both frames. */
  readonly contactShare: number;
}

const DEFAULTS = { nearMetres: 0.03, blockSeconds: 10, contactMetres: 0.03, contactSpeedMetresPerSecond: 0.3 } as const;

/** Per-frame height of the lowest foot point above y = 0, metres (the motion's frames so far). */
export function lowestFootHeights(motion: DanceMotion): Float64Array {
  const feet = footPointIndices(motion.skeleton);
  const stride = motion.skeleton.jointNames.length * 3;
  const out = new Float64Array(motion.frameCount);
  for (let f = 0; f < motion.frameCount; f++) {
    let y = Infinity;
    for (const j of feet) y = Math.min(y, motion.positions[f * stride + j * 3 + 1]);
    out[f] = y;
  }
  return out;
}

export function floorMetrics(motion: DanceMotion, options: FloorMetricsOptions = {}): FloorMetrics {
  const o = { ...DEFAULTS, ...options };
  const frames = motion.frameCount;
  if (frames < 2) throw new Error(`Floor metrics need at least 2 frames, got ${frames}.`);
  const lowest = lowestFootHeights(motion);
  let near = 0;
  let min = Infinity;
  let max = -Infinity;
  for (const y of lowest) {
    if (Math.abs(y) <= o.nearMetres) near++;
    min = Math.min(min, y);
    max = Math.max(max, y);
  }
  const block = Math.round(o.blockSeconds * motion.fps);
  const means: number[] = [];
  for (let b = 0; b + block <= frames; b += block) means.push(mean(lowest.subarray(b, b + block)));
  if (means.length === 0) means.push(mean(lowest));
  const worst = means.reduce((a, b) => (Math.abs(b) > Math.abs(a) ? b : a));

  const feet = footPointIndices(motion.skeleton);
  const stride = motion.skeleton.jointNames.length * 3;
  const p = motion.positions;
  let low = 0;
  let lowSpeed = 0;
  let planted = 0;
  let plantedSpeed = 0;
  for (let f = 1; f < frames; f++) {
    for (const j of feet) {
      const a = (f - 1) * stride + j * 3;
      const b = f * stride + j * 3;
      if (p[a + 1] >= o.contactMetres || p[b + 1] >= o.contactMetres) continue;
      const speed = Math.hypot(p[b] - p[a], p[b + 2] - p[a + 2]) * motion.fps;
      low++;
      lowSpeed += speed;
      if (speed < o.contactSpeedMetresPerSecond) {
        planted++;
        plantedSpeed += speed;
      }
    }
  }
  return {
    frames,
    nearFloorShare: near / frames,
    blockMeansMetres: means,
    worstBlockMeanMetres: worst,
    lowestMinMetres: min,
    lowestMaxMetres: max,
    slidingMetresPerSecond: low ? lowSpeed / low : Number.NaN,
    contactSlidingMetresPerSecond: planted ? plantedSpeed / planted : Number.NaN,
    contactShare: low / ((frames - 1) * feet.length),
  };
}

function mean(values: Float64Array): number {
  let sum = 0;
  for (const v of values) sum += v;
  return sum / values.length;
}
