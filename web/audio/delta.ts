// Time derivatives of feature trajectories as librosa.feature.delta(width=9, mode="interp")
// computes them: a Savitzky–Golay filter of polynomial order = derivative order over 9
// frames. Interior frames use the closed-form convolution; the first and last 4 frames use
// the derivative of the polynomial fitted to the 9 edge frames, which for these orders is
// constant (order 1: the fitted line's slope; order 2: twice the fitted parabola's x²
// coefficient), so it equals the value at the 5th frame from the edge.

export const DELTA_HALF_WIDTH = 4;
const HALF_WIDTH = DELTA_HALF_WIDTH;

/** Savitzky–Golay coefficients for frames t−4..t+4. */
function coefficients(order: 1 | 2): Float64Array {
  const c = new Float64Array(2 * HALF_WIDTH + 1);
  if (order === 1) {
    let norm = 0;
    for (let k = -HALF_WIDTH; k <= HALF_WIDTH; k++) norm += k * k;
    for (let k = -HALF_WIDTH; k <= HALF_WIDTH; k++) c[k + HALF_WIDTH] = k / norm;
  } else {
    // Second derivative of the least-squares parabola a + b·k + c·k² is 2c; with k symmetric,
    // c = Σ (k² − mean k²)·x_k / Σ (k² − mean k²)².
    let meanSquare = 0;
    for (let k = -HALF_WIDTH; k <= HALF_WIDTH; k++) meanSquare += k * k;
    meanSquare /= 2 * HALF_WIDTH + 1;
    let norm = 0;
    for (let k = -HALF_WIDTH; k <= HALF_WIDTH; k++) norm += (k * k - meanSquare) ** 2;
    for (let k = -HALF_WIDTH; k <= HALF_WIDTH; k++) c[k + HALF_WIDTH] = (2 * (k * k - meanSquare)) / norm;
  }
  return c;
}

/** Savitzky–Golay coefficients for frames t−4..t+4, by derivative order. */
export const DELTA_COEFFICIENTS = { 1: coefficients(1), 2: coefficients(2) } as const;
const COEFFICIENTS = DELTA_COEFFICIENTS;

/**
 * Derivative along time of `source` (frames, stride) columns [srcOffset, srcOffset + size),
 * written into `target` (frames, stride) columns [dstOffset, dstOffset + size).
 * Needs frames ≥ 9 (librosa refuses fewer too).
 */
export function timeDerivative(
  source: Float32Array,
  target: Float32Array,
  frames: number,
  stride: number,
  srcOffset: number,
  dstOffset: number,
  size: number,
  order: 1 | 2,
): void {
  if (frames < 2 * HALF_WIDTH + 1) throw new RangeError(`time derivative needs at least 9 frames, got ${frames}`);
  const c = COEFFICIENTS[order];
  for (let t = HALF_WIDTH; t < frames - HALF_WIDTH; t++) {
    for (let j = 0; j < size; j++) {
      let acc = 0;
      for (let k = 0; k < c.length; k++) acc += c[k] * source[(t - HALF_WIDTH + k) * stride + srcOffset + j];
      target[t * stride + dstOffset + j] = acc;
    }
  }
  for (let j = 0; j < size; j++) {
    const head = target[HALF_WIDTH * stride + dstOffset + j];
    const tail = target[(frames - HALF_WIDTH - 1) * stride + dstOffset + j];
    for (let t = 0; t < HALF_WIDTH; t++) {
      target[t * stride + dstOffset + j] = head;
      target[(frames - 1 - t) * stride + dstOffset + j] = tail;
    }
  }
}
