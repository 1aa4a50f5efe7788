// Waveform summary for the timeline: pure, so Node tests it.

/**
 * Min/max envelope of `samples` in `binCount` equal bins.
 * Returns (binCount × 2) [min, max] pairs, each in [-1, 1]; an empty input gives zeros.
 */
export function computePeaks(samples: Float32Array, binCount: number): Float32Array {
  if (!Number.isInteger(binCount) || binCount <= 0) {
    throw new RangeError(`computePeaks: binCount must be a positive integer, got ${binCount}`);
  }
  const peaks = new Float32Array(binCount * 2);
  const n = samples.length;
  if (n === 0) return peaks;
  for (let bin = 0; bin < binCount; bin++) {
    const start = Math.floor((bin * n) / binCount);
    const end = Math.max(start + 1, Math.floor(((bin + 1) * n) / binCount));
    let low = Infinity;
    let high = -Infinity;
    for (let i = start; i < end && i < n; i++) {
      const value = samples[i];
      if (value < low) low = value;
      if (value > high) high = value;
    }
    peaks[bin * 2] = Math.max(-1, low);
    peaks[bin * 2 + 1] = Math.min(1, high);
  }
  return peaks;
}

/** Mixes an AudioBuffer-like set of channels down to mono (the mean), (length,). */
export function mixToMono(channels: readonly Float32Array[]): Float32Array {
  if (channels.length === 0) return new Float32Array(0);
  if (channels.length === 1) return channels[0];
  const length = channels[0].length;
  const mono = new Float32Array(length);
  for (const channel of channels) {
    for (let i = 0; i < length; i++) mono[i] += channel[i];
  }
  const scale = 1 / channels.length;
  for (let i = 0; i < length; i++) mono[i] *= scale;
  return mono;
}
