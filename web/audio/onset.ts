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

/**
 * The onset envelopes of a song whose frames arrive in order. Each frame's mel power goes
 * to dB at once, and each envelope value is computed as soon as its two mel frames are in,
 * with the floor (80 dB below the loudest bin) known so far; `finish` redoes only the
 * values a louder bin later changes: those that read a bin below the song's final floor
 * (a value whose bins are all above it was computed with no bin clamped, as the whole-song
 * computation does). So the envelopes are the whole-song computation's, bit for bit
 * (tests/unit/audio/onset-tempo-stream.test.ts), and most of the work is done while the
 * song is still being read.
 */
export class OnsetStrength {
  readonly frameCount: number;
  /** The mel filters flattened: band b's weights are weights[offsets[b] .. offsets[b+1]) over bins from starts[b]. */
  private readonly starts: Int32Array;
  private readonly offsets: Int32Array;
  private readonly weights: Float64Array;
  /** (frames, 128) mel power in dB, before the floor. */
  private readonly melDb: Float32Array;
  /** Each mel frame's quietest band, dB. */
  private readonly quietestDb: Float32Array;
  private maxDb = -Infinity;
  private framesAdded = 0;
  private envelopesDone = 0;
  private readonly flux = new Float64Array(ONSET_MEL_BANDS);
  readonly mean: Float32Array;
  readonly median: Float32Array;

  constructor(frameCount: number) {
    this.frameCount = frameCount;
    this.melDb = new Float32Array(frameCount * ONSET_MEL_BANDS);
    this.quietestDb = new Float32Array(frameCount);
    this.mean = new Float32Array(frameCount);
    this.median = new Float32Array(frameCount);
    const rows = librosaMelFilters();
    this.starts = Int32Array.from(rows, (r) => r.start);
    this.offsets = new Int32Array(rows.length + 1);
    rows.forEach((r, b) => (this.offsets[b + 1] = this.offsets[b] + r.weights.length));
    this.weights = new Float64Array(this.offsets[rows.length]);
    rows.forEach((r, b) => this.weights.set(r.weights, this.offsets[b]));
  }

  /** Envelope values computed so far (final unless `finish` redoes them), frames [0, n). */
  get envelopesComputed(): number {
    return this.envelopesDone;
  }

  /** Adds frame `index`'s power spectrum (SPECTRUM_BINS,); frames come in order, 0, 1, 2, … */
  addFrame(index: number, power: Float64Array): void {
    if (index !== this.framesAdded) throw new RangeError(`onset: frame ${index} added after ${this.framesAdded} frames`);
    const db = this.melDb;
    const offset = index * ONSET_MEL_BANDS;
    // Stored as float32 first (the mel power), then its dB stored as float32: the whole-song order.
    this.melPower(power, db, offset);
    let quietest = Infinity;
    for (let i = offset; i < offset + ONSET_MEL_BANDS; i++) {
      const v = 10 * Math.log10(Math.max(AMIN, db[i]));
      db[i] = v;
      if (v > this.maxDb) this.maxDb = v;
      if (db[i] < quietest) quietest = db[i];
    }
    this.quietestDb[index] = quietest;
    this.framesAdded++;
    // Envelope value t reads mel frames t − 3 and t − 2.
    const floorDb = this.maxDb - TOP_DB;
    while (this.envelopesDone < this.frameCount && this.envelopesDone - ONSET_SHIFT + ONSET_LAG < this.framesAdded) this.envelope(this.envelopesDone++, floorDb);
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

  /** out[t] = aggregate(max(0, S[t − shift + lag] − S[t − shift])), S the dB clamped to `floorDb`. */
  private envelope(t: number, floorDb: number): void {
    if (t < ONSET_SHIFT) return; // zero, as the arrays start
    const db = this.melDb;
    const flux = this.flux;
    const floor32 = Math.fround(floorDb);
    const current = (t - ONSET_SHIFT + ONSET_LAG) * ONSET_MEL_BANDS;
    const previous = (t - ONSET_SHIFT) * ONSET_MEL_BANDS;
    let sum = 0;
    for (let b = 0; b < ONSET_MEL_BANDS; b++) {
      const a = db[current + b];
      const p = db[previous + b];
      const d = (a < floorDb ? floor32 : a) - (p < floorDb ? floor32 : p);
      const positive = d > 0 ? d : 0;
      flux[b] = positive;
      sum += positive;
    }
    this.mean[t] = sum / ONSET_MEL_BANDS;
    this.median[t] = evenMedian(flux);
  }

  /**
   * After every frame is added: the (frames,) envelopes aggregated by mean and by median,
   * and the frames whose median `finish` changed (so a tempogram computed from the values
   * before can redo what read them).
   */
  finish(): { mean: Float32Array; median: Float32Array; changed: number[] } {
    if (this.framesAdded !== this.frameCount) throw new Error(`onset: finish after ${this.framesAdded} of ${this.frameCount} frames`);
    const floorDb = this.maxDb - TOP_DB;
    const changed: number[] = [];
    for (let t = ONSET_SHIFT; t < this.frameCount; t++) {
      const quietest = Math.min(this.quietestDb[t - ONSET_SHIFT], this.quietestDb[t - ONSET_SHIFT + ONSET_LAG]);
      if (t < this.envelopesDone && !(quietest < floorDb)) continue;
      const before = this.median[t];
      this.envelope(t, floorDb);
      if (t < this.envelopesDone && !Object.is(before, this.median[t])) changed.push(t);
    }
    this.envelopesDone = this.frameCount;
    return { mean: this.mean, median: this.median, changed };
  }
}
