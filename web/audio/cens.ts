// Chroma Energy Normalized Statistics, as librosa.feature.chroma_cens defines them, applied
// to meyda's chroma (librosa starts from a CQT chroma instead; the steps are the same):
// L1-normalize each frame, quantize with thresholds 0.4/0.2/0.1/0.05 (0.25 per step
// passed), smooth along time with a Hann window (41 + 2 points, symmetric, normalized to
// sum 1, zeros beyond the ends), L2-normalize each frame.
import { CHROMA_BINS } from './constants.ts';

const QUANT_STEPS = [0.4, 0.2, 0.1, 0.05];
const QUANT_WEIGHT = 0.25;
const SMOOTH_FRAMES = 41;
/** librosa.util.normalize's threshold: the smallest positive normal float32. */
export const CENS_TINY = 1.1754943508222875e-38;

function smoothingWindow(): Float64Array {
  const length = SMOOTH_FRAMES + 2;
  const w = new Float64Array(length);
  let sum = 0;
  for (let i = 0; i < length; i++) {
    w[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * i) / (length - 1));
    sum += w[i];
  }
  for (let i = 0; i < length; i++) w[i] /= sum;
  return w;
}

/** The CENS smoothing window (43 points, sum 1), centred: frame t uses frames t − 21 .. t + 21. */
export const CENS_WINDOW = smoothingWindow();
const WINDOW = CENS_WINDOW;

/**
 * `chroma`: (frames, 12) non-negative. Writes CENS (frames, 12) into `target` at
 * rows of `stride`, columns [offset, offset + 12).
 */
export function chromaCens(chroma: Float32Array, frames: number, target: Float32Array, stride: number, offset: number): void {
  const quantized = new Float32Array(frames * CHROMA_BINS);
  for (let t = 0; t < frames; t++) quantizeChroma(chroma, t * CHROMA_BINS, quantized, t * CHROMA_BINS);
  const half = Math.floor(WINDOW.length / 2);
  const smoothed = new Float64Array(CHROMA_BINS);
  for (let t = 0; t < frames; t++) {
    smoothed.fill(0);
    const from = Math.max(0, t - half);
    const to = Math.min(frames - 1, t + half);
    for (let s = from; s <= to; s++) {
      const w = WINDOW[s - t + half];
      const base = s * CHROMA_BINS;
      for (let i = 0; i < CHROMA_BINS; i++) smoothed[i] += w * quantized[base + i];
    }
    let l2 = 0;
    for (let i = 0; i < CHROMA_BINS; i++) l2 += smoothed[i] * smoothed[i];
    l2 = Math.sqrt(l2);
    const scale = l2 < CENS_TINY ? 1 : 1 / l2;
    for (let i = 0; i < CHROMA_BINS; i++) target[t * stride + offset + i] = smoothed[i] * scale;
  }
}

/** CENS steps 1–2 for one frame: L1-normalize `chroma[from..+12)`, quantize into `target[to..+12)`. */
export function quantizeChroma(chroma: Float32Array, from: number, target: Float32Array, to: number): void {
  let l1 = 0;
  for (let i = 0; i < CHROMA_BINS; i++) l1 += Math.abs(chroma[from + i]);
  const scale = l1 < CENS_TINY ? 1 : 1 / l1;
  for (let i = 0; i < CHROMA_BINS; i++) {
    const v = chroma[from + i] * scale;
    let q = 0;
    for (const step of QUANT_STEPS) if (v > step) q += QUANT_WEIGHT;
    target[to + i] = q;
  }
}
