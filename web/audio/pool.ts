// Pooling analysis-rate features onto the 10 fps motion grid.
import { ANALYSIS_SAMPLE_RATE_HZ, HOP, MOTION_FPS } from './constants.ts';

/** Motion frames of a song: exactly ceil(duration · 10). */
export function motionFrameCount(durationSeconds: number): number {
  return Math.ceil(durationSeconds * MOTION_FPS - 1e-9);
}

/**
 * `analysis`: (analysisFrames, dim). Returns (motionFrames, dim): motion frame k is the
 * mean of the analysis frames whose centre time i·512/22050 lies in [k/10, (k+1)/10).
 * A motion frame no centre falls in (only possible for the last, partial one) takes the
 * analysis frame nearest its start.
 */
export function poolToMotionGrid(analysis: Float32Array, analysisFrames: number, dim: number, motionFrames: number): Float32Array {
  const motion = new Float32Array(motionFrames * dim);
  const sums = new Float64Array(dim);
  let i = 0;
  for (let k = 0; k < motionFrames; k++) {
    sums.fill(0);
    let count = 0;
    // frame i's centre is in bin k when floor(i·512·10 / 22050) = k (integer arithmetic: exact).
    while (i < analysisFrames && Math.floor((i * HOP * MOTION_FPS) / ANALYSIS_SAMPLE_RATE_HZ) === k) {
      for (let d = 0; d < dim; d++) sums[d] += analysis[i * dim + d];
      count++;
      i++;
    }
    if (count > 0) {
      for (let d = 0; d < dim; d++) motion[k * dim + d] = sums[d] / count;
    } else {
      const nearest = Math.min(analysisFrames - 1, Math.round((k * ANALYSIS_SAMPLE_RATE_HZ) / (MOTION_FPS * HOP)));
      motion.set(analysis.subarray(nearest * dim, nearest * dim + dim), k * dim);
    }
  }
  return motion;
}
