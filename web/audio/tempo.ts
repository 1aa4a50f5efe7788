// Tempo: librosa.feature.tempo's autocorrelation tempogram (8 s Hann windows over the
// onset envelope, linear-ramp padded, each lag profile normalized by its maximum) and its
// log-normal prior around 120 BPM (σ = 1 octave, nothing above 320 BPM):
//   period = argmax_lag log1p(10⁶ · tempogram[lag]) + prior(lag).
// The global tempo aggregates the tempogram by mean over the song, as librosa does.
// For songs whose tempo changes, the same rule is applied to the tempogram of each
// stretch of the song (every DECIMATION frames), which tempo-segments.ts cuts into
// piecewise-constant segments.
import FFT from 'fft.js';
import { ANALYSIS_SAMPLE_RATE_HZ, HOP } from './constants.ts';

/** librosa: time_to_frames(8.0) = floor(8 · 22050 / 512). */
export const TEMPOGRAM_FRAMES = Math.floor((8 * ANALYSIS_SAMPLE_RATE_HZ) / HOP);
const AC_FFT_SIZE = 1024; // ≥ 2·344 − 1: linear (not circular) autocorrelation
const START_BPM = 120;
const STD_OCTAVES = 1;
const MAX_BPM = 320;
/**
 * The tempogram is computed every TEMPOGRAM_STRIDE frames (~93 ms): successive 8 s windows
 * overlap by 99%, so the song's mean over every 4th frame is librosa's mean over all frames
 * to ~1e-3, at a quarter of the cost. Local tempo is read every 8 frames (~0.19 s).
 */
const TEMPOGRAM_STRIDE = 4;
export const LOCAL_TEMPO_DECIMATION = 8;

export function lagToBpm(lag: number): number {
  return (60 * ANALYSIS_SAMPLE_RATE_HZ) / (HOP * lag);
}

/** log prior per lag, −Infinity for lag 0 and for lags faster than MAX_BPM. */
function logPrior(): Float64Array {
  const prior = new Float64Array(TEMPOGRAM_FRAMES);
  let first = 1;
  while (lagToBpm(first) >= MAX_BPM) first++;
  for (let lag = 0; lag < TEMPOGRAM_FRAMES; lag++) {
    if (lag < first) prior[lag] = -Infinity;
    else prior[lag] = -0.5 * ((Math.log2(lagToBpm(lag)) - Math.log2(START_BPM)) / STD_OCTAVES) ** 2;
  }
  return prior;
}

const LOG_PRIOR = logPrior();

/** Shortest lag the prior allows (fastest tempo below MAX_BPM). */
export const MIN_LAG = LOG_PRIOR.findIndex((v) => v > -Infinity);

/**
 * The peak's lag to a fraction of a frame (a parabola through the profile at lag − 1,
 * lag, lag + 1): whole lags are ~5% apart at 130 BPM, too coarse to report a tempo.
 */
function refineLag(profile: Float64Array, lag: number): number {
  if (lag <= 1 || lag >= TEMPOGRAM_FRAMES - 1) return lag;
  const a = profile[lag - 1];
  const b = profile[lag];
  const c = profile[lag + 1];
  const curvature = a - 2 * b + c;
  if (!(curvature < 0)) return lag;
  const offset = (0.5 * (a - c)) / curvature;
  return Math.abs(offset) <= 0.5 ? lag + offset : lag;
}

function bestLag(profile: Float64Array): number {
  let best = 1;
  let bestScore = -Infinity;
  for (let lag = 1; lag < TEMPOGRAM_FRAMES; lag++) {
    const score = Math.log1p(1e6 * profile[lag]) + LOG_PRIOR[lag];
    if (score > bestScore) {
      bestScore = score;
      best = lag;
    }
  }
  return best;
}

export interface TempoEstimate {
  /** librosa's global tempo, its lag refined to a fraction of a frame, BPM; 0 when the envelope is all zeros. */
  globalBpm: number;
  /** (P,) refined best lag of the tempogram at frames 0, D, 2D, ... (P = ceil(frames / D)). */
  localLags: Float32Array;
  /** (P, TEMPOGRAM_FRAMES) the normalized tempogram at those frames. */
  localProfiles: Float32Array;
}

/**
 * The tempogram of an envelope whose values arrive in order: each column (every
 * TEMPOGRAM_STRIDE frames, 8 s of envelope around it) is computed as soon as its values
 * are in (`advance`), the ones that read the end padding in `finish`, which also redoes the
 * columns that read a value changed since (OnsetStrength.finish's `changed`) and sums the
 * columns in order: the same numbers as computing it all from the finished envelope.
 */
export class TempogramStream {
  private readonly n: number;
  private readonly half = Math.floor(TEMPOGRAM_FRAMES / 2);
  private readonly window = new Float64Array(TEMPOGRAM_FRAMES);
  private readonly fft = new FFT(AC_FFT_SIZE);
  private readonly frame = new Float64Array(AC_FFT_SIZE);
  private readonly spectrum = new Float64Array(2 * AC_FFT_SIZE);
  private readonly power = new Float64Array(AC_FFT_SIZE);
  private readonly acOut = new Float64Array(2 * AC_FFT_SIZE);
  /** (columns, TEMPOGRAM_FRAMES): each column's normalized profile. */
  private readonly profiles: Float64Array;
  private readonly columns: number;
  private columnsDone = 0;

  /** `n`: the envelope's length (frames). */
  constructor(n: number) {
    this.n = n;
    this.columns = Math.ceil(n / TEMPOGRAM_STRIDE);
    this.profiles = new Float64Array(this.columns * TEMPOGRAM_FRAMES);
    for (let i = 0; i < TEMPOGRAM_FRAMES; i++) this.window[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * i) / TEMPOGRAM_FRAMES); // periodic Hann
  }

  /** Computes the columns that read only values [0, available) of `onset` (and not its end). */
  advance(onset: Float32Array, available: number): void {
    // Column c reads envelope values up to c·stride + half − 1; one past the end pads with the last value.
    while (this.columnsDone < this.columns) {
      const last = this.columnsDone * TEMPOGRAM_STRIDE + this.half - 1;
      if (last >= available || last >= this.n - 1) return;
      this.column(onset, this.columnsDone++);
    }
  }

  /** np.pad(onset, win/2, mode="linear_ramp", end_values=0) at padded index i. */
  private padded(onset: Float32Array, i: number): number {
    const { n, half } = this;
    if (i < half) return ((n > 0 ? onset[0] : 0) * i) / half;
    if (i >= n + half) return ((n > 0 ? onset[n - 1] : 0) * (half - 1 - (i - n - half))) / half;
    return onset[i - half];
  }

  private column(onset: Float32Array, c: number): void {
    const win = TEMPOGRAM_FRAMES;
    const t = c * TEMPOGRAM_STRIDE;
    const { frame, window, fft, spectrum, power, acOut } = this;
    for (let i = 0; i < win; i++) frame[i] = this.padded(onset, t + i) * window[i];
    fft.realTransform(spectrum, frame);
    for (let k = 0; k <= AC_FFT_SIZE / 2; k++) {
      const re = spectrum[2 * k];
      const im = spectrum[2 * k + 1];
      power[k] = re * re + im * im;
    }
    for (let k = AC_FFT_SIZE / 2 + 1; k < AC_FFT_SIZE; k++) power[k] = power[AC_FFT_SIZE - k];
    // The power spectrum is real and even, so its inverse DFT is its forward DFT / N.
    fft.realTransform(acOut, power);
    const profile = this.profiles.subarray(c * win, (c + 1) * win);
    let max = 0;
    for (let lag = 0; lag < win; lag++) {
      const v = acOut[2 * lag] / AC_FFT_SIZE;
      profile[lag] = v;
      const a = Math.abs(v);
      if (a > max) max = a;
    }
    const scale = max > 1.1754943508222875e-38 ? 1 / max : 1;
    for (let lag = 0; lag < win; lag++) profile[lag] *= scale;
  }

  /** With every value of `onset` final: redoes the columns that read one of `changed` (ascending), computes the rest. */
  finish(onset: Float32Array, changed: readonly number[] = []): TempoEstimate {
    const { n, half, columns } = this;
    const win = TEMPOGRAM_FRAMES;
    // Column c reads values c·stride − half .. c·stride + half − 1.
    const redo = new Uint8Array(this.columnsDone);
    for (const f of changed) {
      const from = Math.max(0, Math.ceil((f - half + 1) / TEMPOGRAM_STRIDE));
      const to = Math.min(this.columnsDone - 1, Math.floor((f + half) / TEMPOGRAM_STRIDE));
      redo.fill(1, from, to + 1);
    }
    for (let c = 0; c < redo.length; c++) if (redo[c]) this.column(onset, c);
    while (this.columnsDone < columns) this.column(onset, this.columnsDone++);
    const meanProfile = new Float64Array(win);
    const localLags = new Float32Array(Math.ceil(n / LOCAL_TEMPO_DECIMATION));
    const localProfiles = new Float32Array(localLags.length * win);
    for (let c = 0; c < columns; c++) {
      const profile = this.profiles.subarray(c * win, (c + 1) * win);
      for (let lag = 0; lag < win; lag++) meanProfile[lag] += profile[lag];
      const t = c * TEMPOGRAM_STRIDE;
      if (t % LOCAL_TEMPO_DECIMATION === 0) {
        const point = t / LOCAL_TEMPO_DECIMATION;
        localLags[point] = refineLag(profile, bestLag(profile));
        localProfiles.set(profile, point * win);
      }
    }
    let any = false;
    for (let i = 0; i < n && !any; i++) any = onset[i] !== 0;
    if (!any) return { globalBpm: 0, localLags, localProfiles };
    for (let lag = 0; lag < win; lag++) meanProfile[lag] /= columns;
    return { globalBpm: lagToBpm(refineLag(meanProfile, bestLag(meanProfile))), localLags, localProfiles };
  }
}

/** The tempo of a whole envelope at once (TempogramStream given it all). */
export function estimateTempo(onset: Float32Array): TempoEstimate {
  return new TempogramStream(onset.length).finish(onset);
}
