// The analysis pipeline: samples in, features + tempo + beats out. Pure TypeScript over
// Float32Array; the Node CLI and the browser's analysis worker both call analyzeSamples.
import {
  ANALYSIS_SAMPLE_RATE_HZ,
  CHROMA_BINS,
  FEATURE_DIM,
  FEATURE_LAYOUT,
  FRAME_SIZE,
  HOP,
  MFCC_COEFFICIENTS,
  SPECTRUM_BINS,
  analysisFrameTimeSeconds,
  type FeatureBlock,
} from './constants.ts';
import { chromaCens } from './cens.ts';
import { timeDerivative } from './delta.ts';
import {
  AUDIO_LIMITS,
  abortedError,
  channelsError,
  corruptError,
  sampleRateError,
  tooLongError,
  tooShortError,
} from './errors.ts';
import { MeydaFeatures } from './meyda-features.ts';
import { OnsetStrength } from './onset.ts';
import { motionFrameCount, poolToMotionGrid } from './pool.ts';
import { StreamingResampler, downmixToMono } from './resample.ts';
import { PowerSpectra } from './spectrum.ts';
import { TempogramStream } from './tempo.ts';
import { tempoSegments } from './tempo-segments.ts';
import { trackBeats } from './beats.ts';
import { nextMacrotask } from '../util/macrotask.ts';

export type AnalysisStage = 'decode' | 'resample' | 'spectrum' | 'tempo' | 'beats';

export interface AnalysisProgress {
  stage: AnalysisStage;
  /** 0..1 over the whole analysis. */
  fraction: number;
}

export interface AnalyzeOptions {
  onProgress?: (progress: AnalysisProgress) => void;
  signal?: AbortSignal;
}

export interface TempoSegmentSeconds {
  startSeconds: number;
  bpm: number;
}

export interface AudioAnalysis {
  durationSeconds: number;
  /** Global tempo (librosa's rule, sub-frame refined), BPM; 0 for silence. */
  tempoBpm: number;
  /** The tempo as a step function; one entry unless the tempo changes. */
  tempoSegments: TempoSegmentSeconds[];
  /** Analysis frames of the beats, ascending. */
  beatFrames: Int32Array;
  /** beatFrames · 512 / 22050, seconds. */
  beatTimesSeconds: Float64Array;
  analysisFrames: number;
  motionFrames: number;
  /** (analysisFrames, 73) features at 22050/512 ≈ 43 fps. */
  analysis: Float32Array;
  /** (motionFrames, 73) features pooled onto the 10 fps grid. */
  motion: Float32Array;
  layout: readonly Readonly<FeatureBlock>[];
  /** Documented conditions worth telling the user (silence, short song). */
  warnings: string[];
}

/** Peak below which a song counts as silent (−80 dBFS): no tempo, no beats. */
const SILENCE_PEAK = 1e-4;
/** Chunks for resampling and frames between progress reports / abort checks. */
export const RESAMPLE_CHUNK = 1 << 18;
const FRAMES_PER_SLICE = 2048;


/** Checks a song against the analysis' limits; returns its duration, seconds. Throws AudioAnalysisError. */
export function checkAnalysisInput(channels: readonly Float32Array[], sampleRateHz: number): number {
  const length = channels[0]?.length ?? 0;
  return checkAnalysisShape(channels.length, length, sampleRateHz, () => {
    if (channels.some((c) => c.length !== length)) throw corruptError('audio', new Error('channels differ in length'));
  });
}

/** checkAnalysisInput for a song known by its shape alone (samples per channel), before its samples are in. */
export function checkAnalysisShape(channelCount: number, length: number, sampleRateHz: number, checkLengths = (): void => undefined): number {
  if (!(Number.isInteger(sampleRateHz) && sampleRateHz >= AUDIO_LIMITS.minSampleRateHz && sampleRateHz <= AUDIO_LIMITS.maxSampleRateHz)) {
    throw sampleRateError(sampleRateHz);
  }
  if (channelCount < 1 || channelCount > AUDIO_LIMITS.maxChannels) throw channelsError(channelCount);
  checkLengths();
  const durationSeconds = length / sampleRateHz;
  if (durationSeconds < AUDIO_LIMITS.minDurationSeconds) throw tooShortError(durationSeconds);
  if (durationSeconds > AUDIO_LIMITS.maxDurationSeconds) throw tooLongError(durationSeconds);
  return durationSeconds;
}

/** Samples at 22050 Hz of `length` samples at `sampleRateHz` (what the resampler gives). */
export function analysisSampleCount(length: number, sampleRateHz: number): number {
  return sampleRateHz === ANALYSIS_SAMPLE_RATE_HZ ? length : Math.ceil((length * ANALYSIS_SAMPLE_RATE_HZ) / sampleRateHz);
}

/**
 * Downmix + our resampler to mono 22050 Hz, in chunks of the source (abortable, with
 * progress 0..1): each piece of output goes to `onChunk` as soon as it is complete, in
 * order, analysisSampleCount samples in all. The chunking never changes the samples.
 */
export async function resampleToAnalysisRate(
  channels: readonly Float32Array[],
  sampleRateHz: number,
  options: AnalyzeOptions,
  report: (fraction: number) => void,
  onChunk: (samples: Float32Array) => void,
): Promise<void> {
  // Downmix chunk by chunk: no song-length intermediate, and the chunk stays in cache.
  const length = channels[0].length;
  const resampler = new StreamingResampler(sampleRateHz, ANALYSIS_SAMPLE_RATE_HZ);
  for (let start = 0; start < length; start += RESAMPLE_CHUNK) {
    const end = Math.min(length, start + RESAMPLE_CHUNK);
    const chunk = resampler.push(downmixToMono(channels.map((c) => c.subarray(start, end))));
    if (chunk.length > 0) onChunk(chunk);
    report(start / length);
    if (options.signal?.aborted) throw abortedError();
    await nextMacrotask();
  }
  const tail = resampler.flush();
  if (tail.length > 0) onChunk(tail);
}

/** Mono 22050 Hz samples, the whole song in one array. */
async function toAnalysisRate(
  channels: readonly Float32Array[],
  sampleRateHz: number,
  options: AnalyzeOptions,
  report: (fraction: number) => void,
): Promise<Float32Array> {
  if (sampleRateHz === ANALYSIS_SAMPLE_RATE_HZ) return downmixToMono(channels);
  const out = new Float32Array(analysisSampleCount(channels[0].length, sampleRateHz));
  let written = 0;
  await resampleToAnalysisRate(channels, sampleRateHz, options, report, (chunk) => {
    out.set(chunk, written);
    written += chunk.length;
  });
  return out;
}

function peakOf(samples: Float32Array): number {
  let peak = 0;
  for (let i = 0; i < samples.length; i++) {
    const a = Math.abs(samples[i]);
    if (a > peak) peak = a;
    else if (!(a <= peak)) return Number.NaN; // NaN sample
  }
  // An infinite sample passes the comparisons above but makes every feature NaN.
  return Number.isFinite(peak) ? peak : Number.NaN;
}

/**
 * Analyses a song. `samples`: one Float32Array per channel (or a mono one), any rate in
 * 8–192 kHz. Throws AudioAnalysisError for input outside the limits or on abort.
 */
export async function analyzeSamples(
  samples: Float32Array | readonly Float32Array[],
  sampleRateHz: number,
  options: AnalyzeOptions = {},
): Promise<AudioAnalysis> {
  const channels = samples instanceof Float32Array ? [samples] : samples;
  const durationSeconds = checkAnalysisInput(channels, sampleRateHz);
  if (options.signal?.aborted) throw abortedError();
  const resampleSpan = sampleRateHz === ANALYSIS_SAMPLE_RATE_HZ ? 0 : 0.25;
  const mono = await toAnalysisRate(channels, sampleRateHz, options, (fraction) =>
    options.onProgress?.({ stage: 'resample', fraction: resampleSpan * fraction }),
  );
  return analyzeMono(mono, durationSeconds, options, resampleSpan);
}

/** The progress of the analysis after `progressStart` (stage weights measured on a 3-minute song). */
const STAGE_SPANS = { decode: [0, 0], resample: [0, 0], spectrum: [0, 0.7], tempo: [0.7, 0.95], beats: [0.95, 1] } as const;

export function analysisProgress(stage: AnalysisStage, fraction: number, progressStart = 0): AnalysisProgress {
  const [a, b] = STAGE_SPANS[stage];
  const local = a + (b - a) * Math.min(1, Math.max(0, fraction));
  return { stage, fraction: progressStart + (1 - progressStart) * local };
}

/**
 * analyzeMono's work with the samples given in order, in chunks of any size: each analysis
 * frame's spectrum, MFCC, chroma and onset bands are computed once its 2048 samples are in
 * (`computeFrames`), the whole-song steps (Δ, CENS, onset envelope, tempo, beats, pooling)
 * in `finish`. Frames are taken in the same pairs and the same order whatever the
 * chunking, so the result is bit-identical to analyzeMono's on the whole signal. This lets
 * a second worker compute features while the first is still resampling
 * (features.worker.ts), where analyzeMono would wait for the whole song.
 */
export class MonoFeatureStream {
  readonly totalSamples: number;
  readonly frameCount: number;
  private readonly durationSeconds: number;
  private readonly samples: Float32Array;
  private written: number;
  private peak = 0;
  private framesDone = 0;
  private readonly warnings: string[];
  private readonly spectra: PowerSpectra;
  private readonly analysis: Float32Array;
  private readonly chroma: Float32Array;
  private readonly meyda = new MeydaFeatures();
  private readonly onset: OnsetStrength;
  private readonly tempogram: TempogramStream;
  private readonly powerA = new Float64Array(SPECTRUM_BINS);
  private readonly powerB = new Float64Array(SPECTRUM_BINS);

  /**
   * `totalSamples`: the whole signal's length at 22050 Hz; `durationSeconds` the source's
   * own (sample count / rate). `filled`: the whole signal at once (then nothing is appended).
   * Throws AudioAnalysisError for a song outside the duration limits, or NaN/infinite samples.
   */
  constructor(totalSamples: number, durationSeconds: number, decodeWarnings: readonly string[] = [], filled?: Float32Array) {
    if (durationSeconds < AUDIO_LIMITS.minDurationSeconds) throw tooShortError(durationSeconds);
    if (durationSeconds > AUDIO_LIMITS.maxDurationSeconds) throw tooLongError(durationSeconds);
    if (filled && filled.length !== totalSamples) throw new RangeError(`filled has ${filled.length} samples, expected ${totalSamples}`);
    this.totalSamples = totalSamples;
    this.durationSeconds = durationSeconds;
    this.warnings = [...decodeWarnings];
    if (durationSeconds < AUDIO_LIMITS.windowSeconds) {
      this.warnings.push(`The song is ${durationSeconds.toFixed(1)} s long, shorter than one 7 s dance window: tempo and beats are less reliable.`);
    }
    this.samples = filled ?? new Float32Array(totalSamples);
    if (filled) this.takePeak(filled);
    this.written = filled ? totalSamples : 0;
    this.spectra = new PowerSpectra(this.samples);
    this.frameCount = this.spectra.frameCount;
    this.analysis = new Float32Array(this.frameCount * FEATURE_DIM);
    this.chroma = new Float32Array(this.frameCount * CHROMA_BINS);
    this.onset = new OnsetStrength(this.frameCount);
    this.tempogram = new TempogramStream(this.frameCount);
  }

  /** Frames whose spectra and features are done (of frameCount). */
  get framesComputed(): number {
    return this.framesDone;
  }

  get samplesIn(): number {
    return this.written;
  }

  /** The next samples of the signal (22050 Hz mono), copied in. */
  append(chunk: Float32Array): void {
    if (this.written + chunk.length > this.totalSamples) {
      throw new RangeError(`more samples than the ${this.totalSamples} announced`);
    }
    this.takePeak(chunk);
    this.samples.set(chunk, this.written);
    this.written += chunk.length;
  }

  /** Computes up to `limit` more frames among those whose samples are all in; returns how many it did. */
  computeFrames(limit = Number.POSITIVE_INFINITY): number {
    const frames = this.frameCount;
    const complete = this.written === this.totalSamples;
    const from = this.framesDone;
    const { spectra, meyda, onset, analysis, chroma, powerA, powerB } = this;
    // Pairs (i, i + 1), i even: frame i + 1 reads samples up to (i + 1)·512 + 1023, so the pair
    // is ready once those are in (frame 0's reflection reads sample 1024 at most, inside that);
    // frames that reflect at the end wait for the last sample.
    let i = from;
    while (i < frames && i - from < limit && (complete || (i + 1) * HOP + FRAME_SIZE / 2 <= this.written)) {
      spectra.readPair(i, powerA, powerB);
      meyda.compute(powerA, analysis, i * FEATURE_DIM, chroma, i * CHROMA_BINS);
      onset.addFrame(i, powerA);
      if (i + 1 < frames) {
        meyda.compute(powerB, analysis, (i + 1) * FEATURE_DIM, chroma, (i + 1) * CHROMA_BINS);
        onset.addFrame(i + 1, powerB);
      }
      i = Math.min(frames, i + 2);
    }
    // The onset envelope and its tempogram go along (finish redoes what a louder bin later changes).
    if (i > from) this.tempogram.advance(onset.median, onset.envelopesComputed);
    this.framesDone = i;
    return i - from;
  }

  /** The whole-song steps, once every sample is in; computes any frames left first. */
  finish(onProgress?: (progress: AnalysisProgress) => void, progressStart = 0): AudioAnalysis {
    if (this.written !== this.totalSamples) throw new Error(`finish with ${this.written} of ${this.totalSamples} samples`);
    this.computeFrames();
    const report = (stage: AnalysisStage, fraction: number): void => onProgress?.(analysisProgress(stage, fraction, progressStart));
    const { analysis, chroma, durationSeconds, warnings } = this;
    const frames = this.frameCount;
    const silent = this.peak < SILENCE_PEAK;
    if (silent) warnings.push('The audio is silent (peak below −80 dBFS): it has no tempo and no beats.');
    timeDerivative(analysis, analysis, frames, FEATURE_DIM, 0, 20, MFCC_COEFFICIENTS, 1);
    timeDerivative(analysis, analysis, frames, FEATURE_DIM, 0, 40, MFCC_COEFFICIENTS, 2);
    chromaCens(chroma, frames, analysis, FEATURE_DIM, 60);
    const envelopes = this.onset.finish();
    for (let i = 0; i < frames; i++) analysis[i * FEATURE_DIM + 72] = envelopes.mean[i];

    report('tempo', 0);
    let tempoBpm = 0;
    let segments = [{ startFrame: 0, bpm: 0 }];
    let beatFrames: Int32Array = new Int32Array(0);
    if (!silent) {
      const estimate = this.tempogram.finish(envelopes.median, envelopes.changed);
      tempoBpm = estimate.globalBpm;
      segments = tempoSegments(estimate, frames);
      report('beats', 0);
      beatFrames = trackBeats(envelopes.median, segments);
    }
    const motionFrames = motionFrameCount(durationSeconds);
    const motion = poolToMotionGrid(analysis, frames, FEATURE_DIM, motionFrames);
    report('beats', 1);
    return {
      durationSeconds,
      tempoBpm,
      tempoSegments: segments.map((s) => ({ startSeconds: analysisFrameTimeSeconds(s.startFrame), bpm: s.bpm })),
      beatFrames,
      beatTimesSeconds: Float64Array.from(beatFrames, (f) => (f * HOP) / ANALYSIS_SAMPLE_RATE_HZ),
      analysisFrames: frames,
      motionFrames,
      analysis,
      motion,
      layout: FEATURE_LAYOUT,
      warnings,
    };
  }

  private takePeak(chunk: Float32Array): void {
    const peak = peakOf(chunk);
    if (Number.isNaN(peak)) throw corruptError('audio', new Error('samples contain NaN or infinity'));
    if (peak > this.peak) this.peak = peak;
  }
}

/**
 * Analyses mono 22050 Hz samples (already resampled, e.g. while decoding under Node).
 * `durationSeconds` is the source's own (sample count / rate), so that both paths agree
 * on the motion frame count.
 */
export async function analyzeMono(
  mono: Float32Array,
  durationSeconds: number,
  options: AnalyzeOptions = {},
  progressStart = 0,
  decodeWarnings: readonly string[] = [],
): Promise<AudioAnalysis> {
  const stream = new MonoFeatureStream(mono.length, durationSeconds, decodeWarnings, mono);
  const frames = stream.frameCount;
  while (stream.framesComputed < frames) {
    stream.computeFrames(FRAMES_PER_SLICE);
    options.onProgress?.(analysisProgress('spectrum', stream.framesComputed / frames, progressStart));
    if (options.signal?.aborted) throw abortedError();
    if (stream.framesComputed < frames) await nextMacrotask();
  }
  if (options.signal?.aborted) throw abortedError();
  return stream.finish(options.onProgress, progressStart);
}
