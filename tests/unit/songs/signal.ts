// Signal checks the song tests share: onset detection on a drum stem, alignment and SNR.

/**
 * Onsets of a percussive signal: a 0.5 ms hop whose energy jumps above `ratio` times the
 * mean of the 10 ms before it (and above `floorFraction` of the loudest hop). Returns
 * times, seconds, with 0.5 ms resolution; onsets closer than `minGapSeconds` merge.
 */
export function detectOnsets(
  samples: Float32Array,
  sampleRateHz: number,
  options: { ratio?: number; floorFraction?: number; minGapSeconds?: number } = {},
): number[] {
  const ratio = options.ratio ?? 10;
  const floorFraction = options.floorFraction ?? 0.01;
  const minGapSeconds = options.minGapSeconds ?? 0.1;
  const hop = Math.max(1, Math.round(sampleRateHz * 0.0005));
  const hops = Math.floor(samples.length / hop);
  const energy = new Float64Array(hops);
  let loudest = 0;
  for (let i = 0; i < hops; i++) {
    let e = 0;
    for (let n = i * hop; n < (i + 1) * hop; n++) e += samples[n] * samples[n];
    energy[i] = e;
    loudest = Math.max(loudest, e);
  }
  const history = 20;
  const onsets: number[] = [];
  let last = Number.NEGATIVE_INFINITY;
  for (let i = 1; i < hops; i++) {
    let past = 0;
    const from = Math.max(0, i - history);
    for (let j = from; j < i; j++) past += energy[j];
    past /= i - from;
    const t = (i * hop) / sampleRateHz;
    if (energy[i] > ratio * past && energy[i] > floorFraction * loudest && t - last >= minGapSeconds) {
      onsets.push(t);
      last = t;
    }
  }
  return onsets;
}

/** For each expected time, the distance to the nearest detected one, seconds. */
export function nearestDistances(expected: ArrayLike<number>, detected: readonly number[]): number[] {
  return Array.from(expected, (t) => detected.reduce((best, d) => Math.min(best, Math.abs(d - t)), Number.POSITIVE_INFINITY));
}

/**
 * Lag (samples, within ±maxLag) that best aligns `decoded` with `reference`:
 * decoded[n + lag] ≈ reference[n], judged on `windowSamples` from `startSample` on.
 */
export function bestLag(
  reference: Float32Array,
  decoded: Float32Array,
  maxLag: number,
  startSample = 22050,
  windowSamples = 44100,
): number {
  let best = Number.NEGATIVE_INFINITY;
  let bestLagSamples = 0;
  const from = Math.max(maxLag, startSample);
  const to = Math.min(from + windowSamples, Math.min(reference.length, decoded.length) - maxLag);
  for (let lag = -maxLag; lag <= maxLag; lag++) {
    let acc = 0;
    for (let n = from; n < to; n += 2) acc += reference[n] * decoded[n + lag];
    if (acc > best) {
      best = acc;
      bestLagSamples = lag;
    }
  }
  return bestLagSamples;
}

/** Signal-to-noise ratio of `decoded` against `reference`, dB, over their common length. */
export function snrDb(reference: Float32Array, decoded: Float32Array): number {
  const length = Math.min(reference.length, decoded.length);
  let signal = 0;
  let noise = 0;
  for (let n = 0; n < length; n++) {
    signal += reference[n] * reference[n];
    const e = decoded[n] - reference[n];
    noise += e * e;
  }
  return 10 * Math.log10(signal / Math.max(noise, 1e-30));
}
