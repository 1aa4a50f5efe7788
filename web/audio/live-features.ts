// The causal, incremental form of analyzeMono's features (live mode): samples arrive in
// chunks of any size, each analysis frame is computed once, when the samples it needs are
// in, and nothing older than those samples is kept. The arithmetic is the whole-song path's
// own (spectrum.ts, meyda-features.ts, onset.ts, delta.ts, cens.ts, pool.ts), so the rows
// equal analyzeMono's on the same samples (tests/unit/audio/live-features.test.ts), with
// one exception a causal analysis cannot avoid: onset strength floors each mel band at
// 80 dB below the loudest bin so far, where the whole song floors at its loudest bin of
// all. The two agree from the moment the loudest bin has been heard.
//
// Latency (what a frame waits for): its 2048-sample spectrum reaches 1024 samples ahead
// (46 ms); its chroma CENS smooths over ±21 frames, so a full feature row is final 21
// frames (0.49 s) after its centre, 0.54 s in all. The onset envelope the beat tracker
// needs waits only for its own spectrum: it is out 46 ms after the frame's centre
// (with its 3-frame librosa shift it even leads by 2 frames).
import { CHROMA_BINS, FEATURE_DIM, FRAME_SIZE, HOP, MFCC_COEFFICIENTS, MOTION_FPS, ONSET_MEL_BANDS, SPECTRUM_BINS, ANALYSIS_SAMPLE_RATE_HZ, analysisFrameCount } from './constants.ts';
import { CENS_TINY, CENS_WINDOW, quantizeChroma } from './cens.ts';
import { DELTA_COEFFICIENTS, DELTA_HALF_WIDTH } from './delta.ts';
import { MeydaFeatures } from './meyda-features.ts';
import { AMIN, ONSET_LAG, ONSET_SHIFT, OnsetStrength, TOP_DB, evenMedian } from './onset.ts';
import { motionFrameCount } from './pool.ts';
import { meydaHanning, splitPairSpectrum } from './spectrum.ts';
import FFT from 'fft.js';

/** What one `push` (or `flush`) produced; every array may be empty. */
export interface LiveFeatureBatch {
  /** Analysis frame index of the first row of `analysis`. */
  readonly firstAnalysisFrame: number;
  /** (rows × 73) final feature rows at 22050/512 ≈ 43 fps. */
  readonly analysis: Float32Array;
  /** Motion frame index of the first row of `motion`. */
  readonly firstMotionFrame: number;
  /** (rows × 73) final rows pooled onto the 10 fps grid. */
  readonly motion: Float32Array;
  /** Analysis frame index of the first value of `onsetMedian` / `levelDb`. */
  readonly firstEnvelopeFrame: number;
  /** The beat tracker's onset envelope (median over bands), as analyzeMono's. */
  readonly onsetMedian: Float32Array;
  /** Level of the newest frame each onset value reads (2 frames back), dB re full scale (−200: digital silence). */
  readonly levelDb: Float32Array;
}

const CENS_HALF = Math.floor(CENS_WINDOW.length / 2);
/** Frames a row waits for after its own spectrum: the CENS smoothing's reach. */
export const ROW_LOOKAHEAD_FRAMES = CENS_HALF;
/** Frames kept per ring: back to t − 4 (Δ) and forward to t + 21 (CENS), with room. */
const RING = 64;
const HANN_POWER_GAIN = 0.375; // mean of the Hann window squared

export class LiveFeatures {
  private readonly window = meydaHanning(FRAME_SIZE);
  private readonly fft = new FFT(FRAME_SIZE);
  private readonly z = new Float64Array(2 * FRAME_SIZE);
  private readonly complex = new Float64Array(2 * FRAME_SIZE);
  private readonly powerA = new Float64Array(SPECTRUM_BINS);
  private readonly powerB = new Float64Array(SPECTRUM_BINS);
  private readonly meyda = new MeydaFeatures();
  private readonly mel = new OnsetStrength(0);
  private readonly flux = new Float64Array(ONSET_MEL_BANDS);
  // Rings indexed by frame % RING.
  private readonly mfcc = new Float32Array(RING * MFCC_COEFFICIENTS);
  private readonly chroma = new Float32Array(RING * CHROMA_BINS);
  private readonly quantized = new Float32Array(RING * CHROMA_BINS);
  private readonly melDb = new Float32Array(RING * ONSET_MEL_BANDS);
  private readonly level = new Float32Array(RING);
  private readonly onsetMean = new Float32Array(RING);
  private readonly smoothed = new Float64Array(CHROMA_BINS);
  /** Samples from absolute index `bufferStart`; only what the next frames reach back to. */
  private buffer = new Float32Array(1 << 14);
  private bufferStart = 0;
  private sampleCount = 0;
  private spectra = 0; // frames whose spectrum is done
  private envelopes = 0; // frames whose onset value is done
  private rows = 0; // frames whose feature row is final
  private maxDb = -Infinity;
  private loudestFrame = 0;
  private motionBin = 0;
  private readonly motionSums = new Float64Array(FEATURE_DIM);
  private motionCount = 0;
  /** The last final row (a motion bin no frame centre falls in takes the nearest). */
  private readonly lastRow = new Float32Array(FEATURE_DIM);
  private flushed = false;

  /** Samples taken in so far (22050 Hz mono). */
  get samplesIn(): number {
    return this.sampleCount;
  }

  /** Samples held right now: the rolling buffer the next frames need (never the whole history). */
  get samplesHeld(): number {
    return this.sampleCount - this.bufferStart;
  }

  /**
   * The first onset frame computed with the loudest mel bin so far already heard; from
   * the song's loudest bin on, onset strength equals the whole-song value.
   */
  get onsetFloorFrame(): number {
    return this.loudestFrame + ONSET_SHIFT - ONSET_LAG;
  }

  /** Adds mono 22050 Hz samples; returns the frames they completed. */
  push(samples: Float32Array): LiveFeatureBatch {
    if (this.flushed) throw new Error('LiveFeatures: push after flush');
    this.append(samples);
    // Frames are taken in pairs (i, i + 1), i even, as the whole-song path does.
    const pairs: number[] = [];
    while ((this.spectra + 1) * HOP + FRAME_SIZE / 2 <= this.sampleCount) {
      pairs.push(this.spectra);
      this.spectra += 2;
    }
    return this.collect(() => {
      for (const i of pairs) this.spectrumPair(i, -1, true);
    }, -1);
  }

  /** The end of the signal: the last frames, reflect-padded at the end as analyzeMono's. */
  flush(): LiveFeatureBatch {
    if (this.flushed) throw new Error('LiveFeatures: flushed twice');
    this.flushed = true;
    const n = this.sampleCount;
    if (n <= FRAME_SIZE / 2) throw new RangeError(`need more than ${FRAME_SIZE / 2} samples for centred frames, got ${n}`);
    const frames = analysisFrameCount(n);
    return this.collect(() => {
      for (let i = this.spectra; i < frames; i += 2) this.spectrumPair(i, n, i + 1 < frames);
      this.spectra = frames;
    }, frames);
  }

  private collect(work: () => void, finalFrames: number): LiveFeatureBatch {
    const firstEnvelopeFrame = this.envelopes;
    const firstAnalysisFrame = this.rows;
    const firstMotionFrame = this.motionBin;
    const envelope: number[] = [];
    const levels: number[] = [];
    const rows: Float32Array[] = [];
    const motion: Float32Array[] = [];
    this.onEnvelope = (median, levelDb) => {
      envelope.push(median);
      levels.push(levelDb);
    };
    this.onRow = (row) => {
      rows.push(row);
      const pooled = this.pool(row);
      if (pooled) motion.push(pooled);
    };
    work();
    if (finalFrames >= 0) this.finish(finalFrames, motion);
    return {
      firstAnalysisFrame,
      analysis: concatRows(rows),
      firstMotionFrame,
      motion: concatRows(motion),
      firstEnvelopeFrame,
      onsetMedian: Float32Array.from(envelope),
      levelDb: Float32Array.from(levels),
    };
  }

  private onEnvelope: (median: number, levelDb: number) => void = () => undefined;
  private onRow: (row: Float32Array) => void = () => undefined;

  private append(samples: Float32Array): void {
    // Keep from the first sample the next spectrum reaches back to; drop the rest.
    const keepFrom = Math.max(0, this.spectra * HOP - FRAME_SIZE / 2);
    const held = this.sampleCount - keepFrom;
    if (keepFrom - this.bufferStart > FRAME_SIZE || held + samples.length > this.buffer.length - (keepFrom - this.bufferStart)) {
      const target = held + samples.length > this.buffer.length ? new Float32Array(2 * (held + samples.length)) : this.buffer;
      if (target === this.buffer) target.copyWithin(0, keepFrom - this.bufferStart, this.sampleCount - this.bufferStart);
      else target.set(this.buffer.subarray(keepFrom - this.bufferStart, this.sampleCount - this.bufferStart));
      this.buffer = target;
      this.bufferStart = keepFrom;
    }
    this.buffer.set(samples, this.sampleCount - this.bufferStart);
    this.sampleCount += samples.length;
  }

  /** Windowed frame `index` into z (stride 2, `part` 0 real / 1 imaginary); `end` ≥ 0 reflects there. */
  private windowed(index: number, end: number, part: 0 | 1): void {
    const start = index * HOP - FRAME_SIZE / 2;
    const x = this.buffer;
    const base = this.bufferStart;
    for (let i = 0; i < FRAME_SIZE; i++) {
      let j = start + i;
      if (j < 0) j = -j; // numpy's "reflect", as PowerSpectra
      else if (end >= 0 && j >= end) j = 2 * (end - 1) - j;
      this.z[2 * i + part] = j >= 0 && (end < 0 || j < end) ? x[j - base] * this.window[i] : 0;
    }
  }

  private spectrumPair(index: number, end: number, withB: boolean): void {
    this.windowed(index, end, 0);
    if (withB) this.windowed(index + 1, end, 1);
    else for (let i = 0; i < FRAME_SIZE; i++) this.z[2 * i + 1] = 0;
    this.fft.transform(this.complex, this.z);
    splitPairSpectrum(this.complex, this.powerA, this.powerB);
    this.frame(index, this.powerA);
    if (withB) this.frame(index + 1, this.powerB);
  }

  private frame(t: number, power: Float64Array): void {
    const r = t % RING;
    this.meyda.compute(power, this.mfcc, r * MFCC_COEFFICIENTS, this.chroma, r * CHROMA_BINS);
    quantizeChroma(this.chroma, r * CHROMA_BINS, this.quantized, r * CHROMA_BINS);
    this.mel.melPower(power, this.melDb, r * ONSET_MEL_BANDS);
    let energy = 2 * power.reduce((a, b) => a + b, 0) - power[0] - power[SPECTRUM_BINS - 1];
    energy /= FRAME_SIZE * FRAME_SIZE * HANN_POWER_GAIN;
    this.level[r] = energy > 1e-20 ? 10 * Math.log10(energy) : -200;
    for (let b = 0; b < ONSET_MEL_BANDS; b++) {
      const db = 10 * Math.log10(Math.max(AMIN, this.melDb[r * ONSET_MEL_BANDS + b]));
      this.melDb[r * ONSET_MEL_BANDS + b] = db;
      if (db > this.maxDb) {
        this.maxDb = db;
        this.loudestFrame = t;
      }
    }
    // Onset frames whose mel frames are in: frame e uses mel frames e − 3 and e − 2.
    while (this.envelopes - ONSET_SHIFT + ONSET_LAG <= t) this.envelope(this.envelopes++);
    // Rows final once the CENS reach (t + 21) is in.
    while (this.rows + CENS_HALF <= t) this.row(this.rows++, -1);
  }

  private envelope(e: number): void {
    let mean = 0;
    let median = 0;
    if (e >= ONSET_SHIFT) {
      const floor = this.maxDb - TOP_DB;
      const current = ((e - ONSET_SHIFT + ONSET_LAG) % RING) * ONSET_MEL_BANDS;
      const previous = ((e - ONSET_SHIFT) % RING) * ONSET_MEL_BANDS;
      let sum = 0;
      for (let b = 0; b < ONSET_MEL_BANDS; b++) {
        const d = Math.max(floor, this.melDb[current + b]) - Math.max(floor, this.melDb[previous + b]);
        const positive = d > 0 ? d : 0;
        this.flux[b] = positive;
        sum += positive;
      }
      mean = sum / ONSET_MEL_BANDS;
      median = evenMedian(this.flux);
    }
    // Float32 as the whole-song envelopes are stored.
    this.onsetMean[e % RING] = mean;
    // The level of the newest frame this onset value reads.
    this.onEnvelope(Math.fround(median), this.level[Math.max(0, e - ONSET_SHIFT + ONSET_LAG) % RING]);
  }

  /** Feature row of frame t; `frames` ≥ 0 is the signal's frame count when flushing. */
  private row(t: number, frames: number): void {
    const out = new Float32Array(FEATURE_DIM);
    out.set(this.mfcc.subarray((t % RING) * MFCC_COEFFICIENTS, (t % RING + 1) * MFCC_COEFFICIENTS), 0);
    // Δ and ΔΔ: the first 4 frames take frame 4's value, the last 4 frame (frames − 5)'s.
    let centre = Math.max(DELTA_HALF_WIDTH, t);
    if (frames >= 0) centre = Math.min(centre, frames - DELTA_HALF_WIDTH - 1);
    for (const [order, offset] of [[1, 20], [2, 40]] as const) {
      const c = DELTA_COEFFICIENTS[order];
      for (let j = 0; j < MFCC_COEFFICIENTS; j++) {
        let acc = 0;
        for (let k = 0; k < c.length; k++) acc += c[k] * this.mfcc[((centre - DELTA_HALF_WIDTH + k) % RING) * MFCC_COEFFICIENTS + j];
        out[offset + j] = acc;
      }
    }
    const smoothed = this.smoothed;
    smoothed.fill(0);
    const last = frames >= 0 ? Math.min(frames - 1, t + CENS_HALF) : t + CENS_HALF;
    for (let s = Math.max(0, t - CENS_HALF); s <= last; s++) {
      const w = CENS_WINDOW[s - t + CENS_HALF];
      const base = (s % RING) * CHROMA_BINS;
      for (let i = 0; i < CHROMA_BINS; i++) smoothed[i] += w * this.quantized[base + i];
    }
    let l2 = 0;
    for (let i = 0; i < CHROMA_BINS; i++) l2 += smoothed[i] * smoothed[i];
    l2 = Math.sqrt(l2);
    const scale = l2 < CENS_TINY ? 1 : 1 / l2;
    for (let i = 0; i < CHROMA_BINS; i++) out[60 + i] = smoothed[i] * scale;
    out[72] = this.onsetMean[t % RING];
    this.lastRow.set(out);
    this.onRow(out);
  }

  /** Adds a final row to its 10 fps bin; returns the previous bin's mean when the bin changes. */
  private pool(row: Float32Array): Float32Array | null {
    const t = this.rows - 1;
    const bin = Math.floor((t * HOP * MOTION_FPS) / ANALYSIS_SAMPLE_RATE_HZ);
    let done: Float32Array | null = null;
    if (bin !== this.motionBin && this.motionCount > 0) {
      done = this.binMean();
      this.motionBin = bin;
    }
    for (let d = 0; d < FEATURE_DIM; d++) this.motionSums[d] += row[d];
    this.motionCount++;
    return done;
  }

  private binMean(): Float32Array {
    const mean = new Float32Array(FEATURE_DIM);
    for (let d = 0; d < FEATURE_DIM; d++) mean[d] = this.motionSums[d] / this.motionCount;
    this.motionSums.fill(0);
    this.motionCount = 0;
    return mean;
  }

  /** At flush: the last rows (zero CENS beyond the end, Δ held), then the last motion bins. */
  private finish(frames: number, motion: Float32Array[]): void {
    while (this.envelopes < frames) this.envelope(this.envelopes++);
    if (frames < 2 * DELTA_HALF_WIDTH + 1) throw new RangeError(`time derivative needs at least 9 frames, got ${frames}`);
    // Rows whose Δ used the interior formula past frames − 5 must take the held tail value:
    // those (≤ 4) are recomputed here only if not yet emitted, which holds since rows lag by 21.
    while (this.rows < frames) this.row(this.rows++, frames);
    const total = motionFrameCount(this.sampleCount / ANALYSIS_SAMPLE_RATE_HZ);
    if (this.motionCount > 0 && this.motionBin < total) {
      motion.push(this.binMean());
      this.motionBin++;
    }
    while (this.motionBin < total) {
      motion.push(Float32Array.from(this.lastRow));
      this.motionBin++;
    }
  }
}

function concatRows(rows: readonly Float32Array[]): Float32Array {
  const out = new Float32Array(rows.length * FEATURE_DIM);
  rows.forEach((r, i) => out.set(r, i * FEATURE_DIM));
  return out;
}
