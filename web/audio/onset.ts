// Onset strength as librosa.onset.onset_strength computes it: a 128-band mel power
// spectrogram (Slaney mel scale and area normalization, 0 Hz to Nyquist), power_to_db
// (amin 1e-10, ref 1, top_db 80 below the song's loudest bin), positive first difference
// at lag 1 aggregated over bands, shifted by lag + n_fft/(2·hop) = 3 frames and trimmed
// to the frame count. The feature channel aggregates by mean (librosa's default); the
// beat tracker's envelope by median (what librosa.beat.beat_track asks for).
import { ANALYSIS_SAMPLE_RATE_HZ, FRAME_SIZE, HOP, ONSET_MEL_BANDS, SPECTRUM_BINS } from './constants.ts';

export const ONSET_LAG = 1;
export const ONSET_SHIFT = ONSET_LAG + Math.floor(FRAME_SIZE / (2 * HOP));
export const AMIN = 1e-10;
export const TOP_DB = 80;

function hzToSlaneyMel(hz: number): number {
  const fSp = 200 / 3;
  const minLogHz = 1000;
  const minLogMel = minLogHz / fSp;
  const logStep = Math.log(6.4) / 27;
  return hz >= minLogHz ? minLogMel + Math.log(hz / minLogHz) / logStep : hz / fSp;
}

function slaneyMelToHz(mel: number): number {
  const fSp = 200 / 3;
  const minLogHz = 1000;
  const minLogMel = minLogHz / fSp;
  const logStep = Math.log(6.4) / 27;
  return mel >= minLogMel ? minLogHz * Math.exp(logStep * (mel - minLogMel)) : fSp * mel;
}

interface MelRow {
  start: number;
  weights: Float64Array;
}

/** librosa.filters.mel(sr=22050, n_fft=2048, n_mels=128), as sparse rows over SPECTRUM_BINS. */
export function librosaMelFilters(bands: number = ONSET_MEL_BANDS): MelRow[] {
  const fmax = ANALYSIS_SAMPLE_RATE_HZ / 2;
  const melMax = hzToSlaneyMel(fmax);
  const edgesHz = new Float64Array(bands + 2);
  for (let i = 0; i < bands + 2; i++) edgesHz[i] = slaneyMelToHz((melMax * i) / (bands + 1));
  const rows: MelRow[] = [];
  for (let b = 0; b < bands; b++) {
    const lowHz = edgesHz[b];
    const centreHz = edgesHz[b + 1];
    const highHz = edgesHz[b + 2];
    const norm = 2 / (highHz - lowHz);
    const dense = new Float64Array(SPECTRUM_BINS);
    let start = -1;
    let end = -1;
    for (let k = 0; k < SPECTRUM_BINS; k++) {
      const hz = (k * ANALYSIS_SAMPLE_RATE_HZ) / FRAME_SIZE;
      const lower = (hz - lowHz) / (centreHz - lowHz);
      const upper = (highHz - hz) / (highHz - centreHz);
      const w = Math.max(0, Math.min(lower, upper)) * norm;
      dense[k] = w;
      if (w > 0) {
        if (start < 0) start = k;
        end = k + 1;
      }
    }
    if (start < 0) rows.push({ start: 0, weights: new Float64Array(0) });
    else rows.push({ start, weights: dense.slice(start, end) });
  }
  return rows;
}

/**
 * The median of an even number of values (the mean of the two middle ones, as numpy's),
 * by Hoare selection in place: linear time, where sorting 128 values a frame was a tenth
 * of the analysis. Reorders `values`.
 */
export function evenMedian(values: Float64Array): number {
  const n = values.length;
  const k = n / 2 - 1; // the lower middle's rank
  let lo = 0;
  let hi = n - 1;
  while (hi > lo) {
    const pivot = values[(lo + hi) >> 1];
    let i = lo;
    let j = hi;
    while (i <= j) {
      while (values[i] < pivot) i++;
      while (values[j] > pivot) j--;
      if (i <= j) {
        const swap = values[i];
        values[i] = values[j];
        values[j] = swap;
        i++;
        j--;
      }
    }
    // Now values[lo..j] ≤ pivot ≤ values[i..hi], and values(j..i) equal the pivot.
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else break;
  }
  // values[k] is the k-th smallest and everything after it is at least as large.
  let upper = Infinity;
  for (let m = k + 1; m < n; m++) if (values[m] < upper) upper = values[m];
  return 0.5 * (values[k] + upper);
}

/** Accumulates the mel power spectrogram frame by frame, then derives the onset envelopes. */
export class OnsetStrength {
  readonly frameCount: number;
  /** The mel filters flattened: band b's weights are weights[offsets[b] .. offsets[b+1]) over bins from starts[b]. */
  private readonly starts: Int32Array;
  private readonly offsets: Int32Array;
  private readonly weights: Float64Array;
  /** (frames, 128) mel power, later turned into dB in place. */
  private readonly melDb: Float32Array;

  constructor(frameCount: number) {
    this.frameCount = frameCount;
    this.melDb = new Float32Array(frameCount * ONSET_MEL_BANDS);
    const rows = librosaMelFilters();
    this.starts = Int32Array.from(rows, (r) => r.start);
    this.offsets = new Int32Array(rows.length + 1);
    rows.forEach((r, b) => (this.offsets[b + 1] = this.offsets[b] + r.weights.length));
    this.weights = new Float64Array(this.offsets[rows.length]);
    rows.forEach((r, b) => this.weights.set(r.weights, this.offsets[b]));
  }

  /** Adds frame `index`'s power spectrum (SPECTRUM_BINS,). */
  addFrame(index: number, power: Float64Array): void {
    this.melPower(power, this.melDb, index * ONSET_MEL_BANDS);
  }

  /** Writes the 128 mel-band powers of one power spectrum into `target` at `offset`. */
  melPower(power: Float64Array, target: Float32Array, offset: number): void {
    const { starts, offsets, weights } = this;
    for (let b = 0; b < ONSET_MEL_BANDS; b++) {
      const shift = starts[b] - offsets[b];
      let acc = 0;
      for (let j = offsets[b]; j < offsets[b + 1]; j++) acc += weights[j] * power[shift + j];
      target[offset + b] = acc;
    }
  }

  /** After every frame is added: (frames,) envelopes aggregated by mean and by median. */
  finish(): { mean: Float32Array; median: Float32Array } {
    const db = this.melDb;
    let maxDb = -Infinity;
    for (let i = 0; i < db.length; i++) {
      const v = 10 * Math.log10(Math.max(AMIN, db[i]));
      db[i] = v;
      if (v > maxDb) maxDb = v;
    }
    const floorDb = maxDb - TOP_DB;
    for (let i = 0; i < db.length; i++) if (db[i] < floorDb) db[i] = floorDb;

    const frames = this.frameCount;
    const mean = new Float32Array(frames);
    const median = new Float32Array(frames);
    const flux = new Float64Array(ONSET_MEL_BANDS);
    for (let t = ONSET_SHIFT; t < frames; t++) {
      // out[t] = aggregate(max(0, S[t − shift + lag] − S[t − shift]))
      const current = (t - ONSET_SHIFT + ONSET_LAG) * ONSET_MEL_BANDS;
      const previous = (t - ONSET_SHIFT) * ONSET_MEL_BANDS;
      let sum = 0;
      for (let b = 0; b < ONSET_MEL_BANDS; b++) {
        const d = db[current + b] - db[previous + b];
        const positive = d > 0 ? d : 0;
        flux[b] = positive;
        sum += positive;
      }
      mean[t] = sum / ONSET_MEL_BANDS;
      median[t] = evenMedian(flux);
    }
    return { mean, median };
  }
}
