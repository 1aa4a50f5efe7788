// The beat alignment score (BAS) as models/danceanyway/eval/metrics.py defines it
// (Bailando's beat_align_score), for the benchmarks that score a dance made in the
// browser: motion beats are the strict local minima of the mean joint speed, Gaussian-
// smoothed with σ = 5 frames at 60 fps (scipy's gaussian_filter1d: reflected edges,
// truncated at 4σ); BAS = mean over music beats of exp(−d² / 2σ²), d the distance to the
// nearest motion beat, σ = 3 frames at 60 fps. Both σ are times, converted by fps / 60.
// tests/unit/bench/beat-alignment.test.ts checks it against metrics.py on the same motion.

const REFERENCE_FPS = 60;
const SMOOTHING_SIGMA_REFERENCE_FRAMES = 5;
const ALIGN_SIGMA_REFERENCE_FRAMES = 3;

/** (frames − 1) mean over joints of |p[t+1] − p[t]|; positions are (frames × joints × 3). */
export function meanJointSpeed(positions: ArrayLike<number>, jointCount: number): Float64Array {
  const J3 = jointCount * 3;
  const frames = Math.floor(positions.length / J3);
  const speed = new Float64Array(Math.max(0, frames - 1));
  for (let t = 0; t + 1 < frames; t++) {
    let sum = 0;
    for (let j = 0; j < jointCount; j++) {
      const a = t * J3 + j * 3;
      const b = a + J3;
      sum += Math.hypot(positions[b] - positions[a], positions[b + 1] - positions[a + 1], positions[b + 2] - positions[a + 2]);
    }
    speed[t] = sum / jointCount;
  }
  return speed;
}

/** scipy.ndimage.gaussian_filter1d(values, sigma) with its defaults (mode 'reflect', truncate 4). */
export function gaussianFilter1d(values: Float64Array, sigma: number): Float64Array {
  const radius = Math.floor(4 * sigma + 0.5);
  const weights = new Float64Array(2 * radius + 1);
  let total = 0;
  for (let k = -radius; k <= radius; k++) total += weights[k + radius] = Math.exp(-0.5 * (k / sigma) ** 2);
  for (let k = 0; k < weights.length; k++) weights[k] /= total;
  const n = values.length;
  // 'reflect': (d c b a | a b c d | d c b a), the edge sample repeated.
  const at = (i: number): number => {
    const period = 2 * n;
    let m = ((i % period) + period) % period;
    if (m >= n) m = period - 1 - m;
    return values[m];
  };
  const out = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    let sum = 0;
    for (let k = -radius; k <= radius; k++) sum += weights[k + radius] * at(i + k);
    out[i] = sum;
  }
  return out;
}

/** Frames of the strict local minima of the smoothed mean joint speed (metrics.motion_beats). */
export function motionBeatFrames(positions: ArrayLike<number>, jointCount: number, fps: number): number[] {
  const frames = Math.floor(positions.length / (jointCount * 3));
  if (frames < 3) throw new Error(`motion beats need at least 3 frames, got ${frames}`);
  const speed = gaussianFilter1d(meanJointSpeed(positions, jointCount), (SMOOTHING_SIGMA_REFERENCE_FRAMES * fps) / REFERENCE_FPS);
  const beats: number[] = [];
  // argrelextrema(…, np.less) with mode 'clip': the ends compare with themselves, never minima.
  for (let t = 1; t + 1 < speed.length; t++) if (speed[t] < speed[t - 1] && speed[t] < speed[t + 1]) beats.push(t);
  return beats;
}

/** Mean over `reference` beats of exp(−d² / 2σ²), d the distance to the nearest of `other` (frames). */
export function beatAlignment(reference: readonly number[], other: readonly number[], sigmaFrames: number): number {
  if (reference.length === 0) throw new Error('beat alignment needs at least one reference beat');
  if (other.length === 0) return 0;
  let sum = 0;
  for (const r of reference) {
    let nearest = Infinity;
    for (const o of other) nearest = Math.min(nearest, (r - o) ** 2);
    sum += Math.exp(-nearest / (2 * sigmaFrames ** 2));
  }
  return sum / reference.length;
}

export interface BeatAlignmentScores {
  /** metrics.py's BAS: each music beat against its nearest motion beat. */
  readonly bas: number;
  /** The other way: each motion beat against its nearest music beat (does the dance move off the beat?). */
  readonly motionToMusic: number;
  readonly musicBeats: number;
  readonly motionBeats: number;
}

/**
 * BAS of a motion (frames × joints × 3 world positions at `fps`) against music beat frames
 * (beats outside the motion are dropped, as metrics.beat_align_score does), and the reverse.
 */
export function beatAlignScores(positions: ArrayLike<number>, jointCount: number, musicBeatFrames: readonly number[], fps: number): BeatAlignmentScores {
  const frames = Math.floor(positions.length / (jointCount * 3));
  const music = musicBeatFrames.filter((f) => f >= 0 && f < frames);
  const motion = motionBeatFrames(positions, jointCount, fps);
  const sigma = (ALIGN_SIGMA_REFERENCE_FRAMES * fps) / REFERENCE_FPS;
  return {
    bas: beatAlignment(music, motion, sigma),
    motionToMusic: motion.length ? beatAlignment(motion, music, sigma) : 0,
    musicBeats: music.length,
    motionBeats: motion.length,
  };
}
