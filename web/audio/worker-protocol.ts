// Messages between the UI thread (client.ts) and the analysis worker. Sample and feature
// buffers travel as transferables: nothing is copied.
import type { AnalysisProgress, AudioAnalysis } from './analyze.ts';
import type { AudioErrorCode } from './errors.ts';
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

export interface CancelRequest {
  type: 'cancel';
  id: number;
}

/** Live mode (microphone): start, chunks of samples, stop; `id` names the Listen. */
export type LiveRequest =
  | { type: 'live-start'; id: number; sampleRateHz: number; samples: MessagePort }
  | { type: 'live-samples'; id: number; samples: Float32Array }
  | { type: 'live-stop'; id: number };

export type WorkerRequest = AnalyzeRequest | CancelRequest | LiveRequest;

/** AudioAnalysis as it crosses the thread boundary (structured clone keeps the typed arrays). */
export type AnalysisPayload = Omit<AudioAnalysis, 'layout'> & { layout: FeatureBlock[] };

export type WorkerResponse =
  | { type: 'progress'; id: number; progress: AnalysisProgress }
  | { type: 'result'; id: number; result: AnalysisPayload }
  | { type: 'error'; id: number; code: AudioErrorCode | 'internal'; userMessage: string }
  | { type: 'live-batch'; id: number; batch: LiveAnalysisBatch };

export function isWorkerRequest(value: unknown): value is WorkerRequest {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { type?: unknown; id?: unknown };
  return (v.type === 'analyze' || v.type === 'cancel' || v.type === 'live-start' || v.type === 'live-samples' || v.type === 'live-stop') && typeof v.id === 'number';
}

export function isWorkerResponse(value: unknown): value is WorkerResponse {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { type?: unknown; id?: unknown };
  return (v.type === 'progress' || v.type === 'result' || v.type === 'error' || v.type === 'live-batch') && typeof v.id === 'number';
}
