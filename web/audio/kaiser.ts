// Kaiser-windowed sinc filter design (Kaiser's formulas for β and length).

/** Zeroth-order modified Bessel function of the first kind (series; converges fast for β ≤ 20). */
export function besselI0(x: number): number {
  let sum = 1;
  let term = 1;
  const q = (x * x) / 4;
  for (let k = 1; k < 64; k++) {
    term *= q / (k * k);
    sum += term;
    if (term < sum * 1e-17) break;
  }
  return sum;
}

export function kaiserBeta(attenuationDb: number): number {
  if (attenuationDb > 50) return 0.1102 * (attenuationDb - 8.7);
  if (attenuationDb >= 21) return 0.5842 * (attenuationDb - 21) ** 0.4 + 0.07886 * (attenuationDb - 21);
  return 0;
}

/** Filter length (taps) for a transition width in cycles per sample. */
export function kaiserLength(attenuationDb: number, transition: number): number {
  return Math.ceil((attenuationDb - 7.95) / (14.36 * transition)) + 1;
}

/**
 * The windowed sinc h(t) = 2·cutoff·sinc(2·cutoff·t)·w(t / halfSpan), t in samples,
 * cutoff in cycles per sample, the Kaiser window reaching zero at |t| = halfSpan.
 */
export function windowedSinc(t: number, cutoff: number, halfSpan: number, beta: number, i0Beta: number): number {
  const u = t / halfSpan;
  if (Math.abs(u) >= 1) return 0;
  const window = besselI0(beta * Math.sqrt(1 - u * u)) / i0Beta;
  const x = 2 * cutoff * t;
  const sinc = x === 0 ? 1 : Math.sin(Math.PI * x) / (Math.PI * x);
  return 2 * cutoff * sinc * window;
}

/** Symmetric low-pass of odd length 2·half + 1, normalized to unit DC gain. */
export function lowpassTaps(cutoff: number, transition: number, attenuationDb: number): Float64Array {
  const half = Math.ceil(kaiserLength(attenuationDb, transition) / 2);
  const beta = kaiserBeta(attenuationDb);
  const i0Beta = besselI0(beta);
  const taps = new Float64Array(2 * half + 1);
  let sum = 0;
  for (let j = 0; j < taps.length; j++) {
    taps[j] = windowedSinc(j - half, cutoff, half + 1, beta, i0Beta);
    sum += taps[j];
  }
  for (let j = 0; j < taps.length; j++) taps[j] /= sum;
  return taps;
}
