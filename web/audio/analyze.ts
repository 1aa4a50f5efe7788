// The analysis pipeline: samples in, features + tempo + beats out. Pure TypeScript over
// Float32Array; the Node CLI and the browser's analysis worker both call analyzeSamples.
import {
  ANALYSIS_SAMPLE_RATE_HZ,
  CHROMA_BINS,
  FEATURE_DIM,
  FEATURE_LAYOUT,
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
import { estimateTempo } from './tempo.ts';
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
const RESAMPLE_CHUNK = 1 << 18;
const FRAMES_PER_SLICE = 2048;


function checkInput(channels: readonly Float32Array[], sampleRateHz: number): number {
  if (!(Number.isInteger(sampleRateHz) && sampleRateHz >= AUDIO_LIMITS.minSampleRateHz && sampleRateHz <= AUDIO_LIMITS.maxSampleRateHz)) {
    throw sampleRateError(sampleRateHz);
  }
  if (channels.length < 1 || channels.length > AUDIO_LIMITS.maxChannels) throw channelsError(channels.length);
  const length = channels[0].length;
  if (channels.some((c) => c.length !== length)) throw corruptError('audio', new Error('channels differ in length'));
  const durationSeconds = length / sampleRateHz;
  if (durationSeconds < AUDIO_LIMITS.minDurationSeconds) throw tooShortError(durationSeconds);
  if (durationSeconds > AUDIO_LIMITS.maxDurationSeconds) throw tooLongError(durationSeconds);
  return durationSeconds;
}

/** Mono 22050 Hz samples: downmix then our resampler, in chunks (abortable, with progress). */
async function toAnalysisRate(
  channels: readonly Float32Array[],
  sampleRateHz: number,
  options: AnalyzeOptions,
  report: (fraction: number) => void,
): Promise<Float32Array> {
  if (sampleRateHz === ANALYSIS_SAMPLE_RATE_HZ) return downmixToMono(channels);
  // Downmix chunk by chunk: no song-length intermediate, and the chunk stays in cache.
  const length = channels[0].length;
  const resampler = new StreamingResampler(sampleRateHz, ANALYSIS_SAMPLE_RATE_HZ);
  const out = new Float32Array(Math.ceil((length * ANALYSIS_SAMPLE_RATE_HZ) / sampleRateHz));
  let written = 0;
  for (let start = 0; start < length; start += RESAMPLE_CHUNK) {
    const end = Math.min(length, start + RESAMPLE_CHUNK);
    const chunk = resampler.push(downmixToMono(channels.map((c) => c.subarray(start, end))));
    out.set(chunk, written);
    written += chunk.length;
    report(start / length);
    if (options.signal?.aborted) throw abortedError();
    await nextMacrotask();
  }
  out.set(resampler.flush(), written);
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
  const durationSeconds = checkInput(channels, sampleRateHz);
  if (options.signal?.aborted) throw abortedError();
  const resampleSpan = sampleRateHz === ANALYSIS_SAMPLE_RATE_HZ ? 0 : 0.25;
  const mono = await toAnalysisRate(channels, sampleRateHz, options, (fraction) =>
    options.onProgress?.({ stage: 'resample', fraction: resampleSpan * fraction }),
  );
  return analyzeMono(mono, durationSeconds, options, resampleSpan);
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
  if (durationSeconds < AUDIO_LIMITS.minDurationSeconds) throw tooShortError(durationSeconds);
  if (durationSeconds > AUDIO_LIMITS.maxDurationSeconds) throw tooLongError(durationSeconds);
  const warnings: string[] = [...decodeWarnings];
  if (durationSeconds < AUDIO_LIMITS.windowSeconds) {
    warnings.push(`The song is ${durationSeconds.toFixed(1)} s long, shorter than one 7 s dance window: tempo and beats are less reliable.`);
  }
  // Stage weights for progress (fractions of what follows progressStart), measured on a 3-minute song.
  const span = { decode: [0, 0], resample: [0, 0], spectrum: [0, 0.7], tempo: [0.7, 0.95], beats: [0.95, 1] } as const;
  const report = (stage: AnalysisStage, fraction: number): void => {
    const [a, b] = span[stage];
    const local = a + (b - a) * Math.min(1, Math.max(0, fraction));
    options.onProgress?.({ stage, fraction: progressStart + (1 - progressStart) * local });
  };
  const peak = peakOf(mono);
  if (Number.isNaN(peak)) throw corruptError('audio', new Error('samples contain NaN or infinity'));
  const silent = peak < SILENCE_PEAK;
  if (silent) warnings.push('The audio is silent (peak below −80 dBFS): it has no tempo and no beats.');

  const spectra = new PowerSpectra(mono);
  const frames = spectra.frameCount;
  const analysis = new Float32Array(frames * FEATURE_DIM);
  const chroma = new Float32Array(frames * CHROMA_BINS);
  const meyda = new MeydaFeatures();
  const onset = new OnsetStrength(frames);
  const powerA = new Float64Array(SPECTRUM_BINS);
  const powerB = new Float64Array(SPECTRUM_BINS);
  for (let start = 0; start < frames; start += FRAMES_PER_SLICE) {
    const end = Math.min(frames, start + FRAMES_PER_SLICE);
    for (let i = start; i < end; i += 2) {
      spectra.readPair(i, powerA, powerB);
      meyda.compute(powerA, analysis, i * FEATURE_DIM, chroma, i * CHROMA_BINS);
      onset.addFrame(i, powerA);
      if (i + 1 < frames) {
        meyda.compute(powerB, analysis, (i + 1) * FEATURE_DIM, chroma, (i + 1) * CHROMA_BINS);
        onset.addFrame(i + 1, powerB);
      }
    }
    report('spectrum', end / frames);
    if (options.signal?.aborted) throw abortedError();
    if (end < frames) await nextMacrotask();
  }
  timeDerivative(analysis, analysis, frames, FEATURE_DIM, 0, 20, MFCC_COEFFICIENTS, 1);
  timeDerivative(analysis, analysis, frames, FEATURE_DIM, 0, 40, MFCC_COEFFICIENTS, 2);
  chromaCens(chroma, frames, analysis, FEATURE_DIM, 60);
  const envelopes = onset.finish();
  for (let i = 0; i < frames; i++) analysis[i * FEATURE_DIM + 72] = envelopes.mean[i];

  report('tempo', 0);
  if (options.signal?.aborted) throw abortedError();
  let tempoBpm = 0;
  let segments = [{ startFrame: 0, bpm: 0 }];
  let beatFrames: Int32Array = new Int32Array(0);
  if (!silent) {
    const estimate = estimateTempo(envelopes.median);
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
