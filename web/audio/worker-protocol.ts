// Messages between the UI thread (client.ts) and the analysis worker. Sample and feature
// buffers travel as transferables: nothing is copied.
import type { AnalysisProgress, AudioAnalysis } from './analyze.ts';
import type { AudioErrorCode } from './errors.ts';
import type { FeatureBlock } from './constants.ts';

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

export type WorkerRequest = AnalyzeRequest | CancelRequest;

/** AudioAnalysis as it crosses the thread boundary (structured clone keeps the typed arrays). */
export type AnalysisPayload = Omit<AudioAnalysis, 'layout'> & { layout: FeatureBlock[] };

export type WorkerResponse =
  | { type: 'progress'; id: number; progress: AnalysisProgress }
  | { type: 'result'; id: number; result: AnalysisPayload }
  | { type: 'error'; id: number; code: AudioErrorCode | 'internal'; userMessage: string };

export function isWorkerRequest(value: unknown): value is WorkerRequest {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { type?: unknown; id?: unknown };
  return (v.type === 'analyze' || v.type === 'cancel') && typeof v.id === 'number';
}

export function isWorkerResponse(value: unknown): value is WorkerResponse {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { type?: unknown; id?: unknown };
  return (v.type === 'progress' || v.type === 'result' || v.type === 'error') && typeof v.id === 'number';
}
