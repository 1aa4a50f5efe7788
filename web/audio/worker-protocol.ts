// Messages between the UI thread (client.ts) and the analysis worker. Sample and feature
// buffers travel as transferables: nothing is copied.
import type { AnalysisProgress, AudioAnalysis } from './analyze.ts';
import { isAudioAnalysisError, type AudioErrorCode } from './errors.ts';
import type { FeatureBlock } from './constants.ts';
import type { LiveAnalysisBatch } from './live-analysis.ts';

export interface AnalyzeRequest {
  type: 'analyze';
  id: number;
  /** One array per channel at the file's own rate. */
  channels: Float32Array[];
  sampleRateHz: number;
  /** Warnings from decoding, passed through into the result. */
  decodeWarnings: string[];
}

/**
 * The client's first message: `oneWorker` analyses without the feature worker (same
 * result, one core), which is then never started.
 */
export interface ConfigureRequest {
  type: 'configure';
  id: 0;
  oneWorker: boolean;
}

/**
 * A song whose decoding is still going on (an MP3 decoded in parts, decode-browser.ts): the
 * samples come in order as each part is decoded, `totalSamples` per channel in all, then
 * `stream-close` with the decode's warnings. The result is analyzeSamples' on the whole.
 */
export type StreamRequest =
  | { type: 'stream-open'; id: number; sampleRateHz: number; channelCount: number; totalSamples: number }
  | { type: 'stream-samples'; id: number; channels: Float32Array[] }
  | { type: 'stream-close'; id: number; decodeWarnings: string[] };

export interface CancelRequest {
  type: 'cancel';
  id: number;
}

/** Live mode (microphone): start, chunks of samples, stop; `id` names the Listen. */
export type LiveRequest =
  | { type: 'live-start'; id: number; sampleRateHz: number; samples: MessagePort }
  | { type: 'live-samples'; id: number; samples: Float32Array }
  | { type: 'live-stop'; id: number };

export type WorkerRequest = ConfigureRequest | AnalyzeRequest | StreamRequest | CancelRequest | LiveRequest;

/** AudioAnalysis as it crosses the thread boundary (structured clone keeps the typed arrays). */
export type AnalysisPayload = Omit<AudioAnalysis, 'layout'> & { layout: FeatureBlock[] };

/** A result ready to post (warnings given first, then the analysis' own) and the buffers to transfer with it. */
export function analysisPayload(result: AudioAnalysis | AnalysisPayload, warningsFirst: readonly string[] = []): { payload: AnalysisPayload; transfer: Transferable[] } {
  const payload: AnalysisPayload = { ...result, layout: result.layout.map((b) => ({ ...b })), warnings: [...warningsFirst, ...result.warnings] };
  const transfer = [payload.analysis.buffer, payload.motion.buffer, payload.beatFrames.buffer, payload.beatTimesSeconds.buffer] as Transferable[];
  return { payload, transfer };
}

/** What a failed analysis tells the person: the error's own message, or an unexpected failure to report. */
export function analysisFailure(error: unknown): { code: AudioErrorCode | 'internal'; userMessage: string } {
  if (isAudioAnalysisError(error)) return { code: error.code, userMessage: error.userMessage };
  const detail = error instanceof Error ? error.message : String(error);
  return { code: 'internal', userMessage: `The audio analysis failed unexpectedly (${detail}). Please report this with the file you used.` };
}

export type WorkerResponse =
  | { type: 'progress'; id: number; progress: AnalysisProgress }
  | { type: 'result'; id: number; result: AnalysisPayload }
  | { type: 'error'; id: number; code: AudioErrorCode | 'internal'; userMessage: string }
  | { type: 'live-batch'; id: number; batch: LiveAnalysisBatch };

export function isWorkerRequest(value: unknown): value is WorkerRequest {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { type?: unknown; id?: unknown };
  return (v.type === 'configure' || v.type === 'analyze' || v.type === 'stream-open' || v.type === 'stream-samples' || v.type === 'stream-close' || v.type === 'cancel' || v.type === 'live-start' || v.type === 'live-samples' || v.type === 'live-stop') && typeof v.id === 'number';
}

export function isWorkerResponse(value: unknown): value is WorkerResponse {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { type?: unknown; id?: unknown };
  return (v.type === 'progress' || v.type === 'result' || v.type === 'error' || v.type === 'live-batch') && typeof v.id === 'number';
}

/**
 * Messages between the analysis worker and its feature worker (features.worker.ts): the
 * analysis worker resamples and sends each resampled piece as soon as it is done; the
 * feature worker computes the features of the frames it already has meanwhile.
 */
export type FeatureRequest =
  | { type: 'start'; id: number; totalSamples: number; durationSeconds: number }
  | { type: 'samples'; id: number; samples: Float32Array }
  | { type: 'end'; id: number }
  | { type: 'cancel'; id: number };

export type FeatureResponse =
  | { type: 'progress'; id: number; progress: AnalysisProgress }
  | { type: 'result'; id: number; result: AnalysisPayload }
  | { type: 'error'; id: number; code: AudioErrorCode | 'internal'; userMessage: string };

export function isFeatureRequest(value: unknown): value is FeatureRequest {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { type?: unknown; id?: unknown };
  return (v.type === 'start' || v.type === 'samples' || v.type === 'end' || v.type === 'cancel') && typeof v.id === 'number';
}

export function isFeatureResponse(value: unknown): value is FeatureResponse {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { type?: unknown; id?: unknown };
  return (v.type === 'progress' || v.type === 'result' || v.type === 'error') && typeof v.id === 'number';
}
