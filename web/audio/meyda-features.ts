// MFCC and chroma exactly as meyda 5.6 defines them, over a spectrum computed once.
//
// meyda's extractors take one frame at a time and allocate per call (its melBands makes
// 40 arrays of 1024 per frame: ~0.8 ms a frame, 30× real time). Here meyda builds the
// filter banks (its createMelFilterBank / createChromaFilterBank, obtained through
// Meyda.extract so the public entry point is used on both Node and the browser) and the
// per-frame arithmetic is meyda's, written without allocation:
//   MFCC:   amp = |X_k| (k < 1024), mel_i = Σ_k F_ik·amp_k², c_j = 2·Σ_i log(mel_i + 1)·cos(π/M·(i+½)·j)
//   chroma: c_i = Σ_k C_ik·amp_k, then divided by max_i c_i.
// tests/unit/audio/meyda-features.test.ts checks both against Meyda.extract.
import Meyda from 'meyda';
import { CHROMA_BINS, FRAME_SIZE, MFCC_COEFFICIENTS, MFCC_MEL_BANDS, ANALYSIS_SAMPLE_RATE_HZ } from './constants.ts';

/**
 * A frame whose strongest bin is below this power has no chroma (all zeros). A full-scale
 * sine peaks near 512² ≈ 2.6e5 in meyda's unnormalized spectrum; 1e-10 is ~155 dB below,
 * under any real signal's noise floor but above FFT rounding residue (~1e-16 of a loud
 * neighbour frame sharing the complex FFT), which the max-normalization would blow up
 * into a full-scale chroma that differs between two decoders.
 */
const SILENT_FRAME_POWER = 1e-10;

/** meyda's spectrum length: bins 0..bufferSize/2 − 1 (it drops the Nyquist bin). */
const MEYDA_BINS = FRAME_SIZE / 2;

function asMatrix(value: unknown, what: string, rows: number): number[][] {
  if (!Array.isArray(value) || value.length !== rows) throw new Error(`meyda ${what}: expected ${rows} rows`);
  return value.map((row: unknown) => {
    if (!Array.isArray(row) && !(row instanceof Float32Array)) throw new Error(`meyda ${what}: bad row`);
    return Array.from(row as ArrayLike<number>);
  });
}

/** Configures meyda for the analysis grid and returns its filter banks. */
export function configureMeyda(): { melFilterBank: number[][]; chromaFilterBank: number[][] } {
  Meyda.bufferSize = FRAME_SIZE;
  Meyda.sampleRate = ANALYSIS_SAMPLE_RATE_HZ;
  Meyda.melBands = MFCC_MEL_BANDS;
  Meyda.numberOfMFCCCoefficients = MFCC_COEFFICIENTS;
  Meyda.chromaBands = CHROMA_BINS;
  Meyda.windowingFunction = 'hanning';
  // meyda builds (and caches on itself) both banks on the first extract with these settings.
  Meyda.extract(['mfcc', 'chroma'], new Float32Array(FRAME_SIZE));
  const banks = Meyda as unknown as { melFilterBank?: unknown; chromaFilterBank?: unknown };
  return {
    melFilterBank: asMatrix(banks.melFilterBank, 'melFilterBank', MFCC_MEL_BANDS),
    chromaFilterBank: asMatrix(banks.chromaFilterBank, 'chromaFilterBank', CHROMA_BINS),
  };
}

/** A filter's non-zero span. */
interface SparseRow {
  start: number;
  weights: Float64Array;
}

function sparseRows(bank: number[][]): SparseRow[] {
  return bank.map((row) => {
    let start = 0;
    while (start < MEYDA_BINS && row[start] === 0) start++;
    let end = MEYDA_BINS;
    while (end > start && row[end - 1] === 0) end--;
    return { start, weights: Float64Array.from(row.slice(start, end)) };
  });
}

export class MeydaFeatures {
  private readonly melRows: SparseRow[];
  /**
   * meyda's chroma weights per pitch class, sparse: they are Gaussians in log frequency,
   * so all but ~1.2 per spectrum bin are below 1e-12 of the largest (dropped: the chroma
   * changes by < 1e-11 relative, and the loop does a tenth of the work).
   */
  private readonly chromaRows: { bins: Int32Array; weights: Float64Array }[];
  /** (MFCC_COEFFICIENTS, MFCC_MEL_BANDS): the dct package's cos table, scale 2 folded in. */
  private readonly dct: Float64Array;
  private readonly logMel = new Float64Array(MFCC_MEL_BANDS);
  private readonly amp = new Float64Array(MEYDA_BINS);

  constructor() {
    const { melFilterBank, chromaFilterBank } = configureMeyda();
    this.melRows = sparseRows(melFilterBank);
    let largest = 0;
    for (const row of chromaFilterBank) for (let k = 0; k < MEYDA_BINS; k++) largest = Math.max(largest, Math.abs(row[k]));
    this.chromaRows = chromaFilterBank.map((row) => {
      const bins: number[] = [];
      for (let k = 0; k < MEYDA_BINS; k++) if (Math.abs(row[k]) > 1e-12 * largest) bins.push(k);
      return { bins: Int32Array.from(bins), weights: Float64Array.from(bins, (k) => row[k]) };
    });
    this.dct = new Float64Array(MFCC_COEFFICIENTS * MFCC_MEL_BANDS);
    for (let j = 0; j < MFCC_COEFFICIENTS; j++) {
      for (let i = 0; i < MFCC_MEL_BANDS; i++) {
        this.dct[j * MFCC_MEL_BANDS + i] = 2 * Math.cos((Math.PI / MFCC_MEL_BANDS) * (i + 0.5) * j);
      }
    }
  }

  /**
   * From one frame's power spectrum (SPECTRUM_BINS,) writes the MFCC (20) at
   * mfcc[mfccOffset..] and meyda's max-normalized chroma (12) at chroma[chromaOffset..].
   */
  compute(power: Float64Array, mfcc: Float32Array, mfccOffset: number, chroma: Float32Array, chromaOffset: number): void {
    const amp = this.amp;
    let peakPower = 0;
    for (let k = 0; k < MEYDA_BINS; k++) {
      amp[k] = Math.sqrt(power[k]);
      if (power[k] > peakPower) peakPower = power[k];
    }
    const logMel = this.logMel;
    for (let i = 0; i < MFCC_MEL_BANDS; i++) {
      const { start, weights } = this.melRows[i];
      let energy = 0;
      for (let k = 0; k < weights.length; k++) energy += weights[k] * power[start + k];
      logMel[i] = Math.log(energy + 1);
    }
    const dct = this.dct;
    for (let j = 0; j < MFCC_COEFFICIENTS; j++) {
      let acc = 0;
      const row = j * MFCC_MEL_BANDS;
      for (let i = 0; i < MFCC_MEL_BANDS; i++) acc += logMel[i] * dct[row + i];
      mfcc[mfccOffset + j] = acc;
    }
    let max = -Infinity;
    for (let i = 0; i < CHROMA_BINS; i++) {
      const { bins, weights } = this.chromaRows[i];
      let acc = 0;
      for (let j = 0; j < bins.length; j++) acc += amp[bins[j]] * weights[j];
      chroma[chromaOffset + i] = acc;
      if (acc > max) max = acc;
    }
    if (peakPower < SILENT_FRAME_POWER) {
      // Digital silence: meyda would max-normalize rounding residue into a full-scale chroma.
      for (let i = 0; i < CHROMA_BINS; i++) chroma[chromaOffset + i] = 0;
    } else if (max > 0) {
      for (let i = 0; i < CHROMA_BINS; i++) chroma[chromaOffset + i] /= max;
    }
  }
}
