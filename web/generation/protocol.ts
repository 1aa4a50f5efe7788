// Messages between the app (client.ts) and the generation worker (generation.worker.ts).
import type { BackendName, BackendReport } from './onnx.ts';
import type { ModelFileUrls, ModelOrigin } from './model-store.ts';
import type { SkeletonDefinition } from '../motion/types.ts';
import type { WindowResult } from './engine.ts';

export type ToWorker =
  | {
      readonly type: 'open';
      readonly modelsUrl: string;
      /** Per-file URLs of a bundled model set (modelsUrl then only names it). */
      readonly modelFiles?: ModelFileUrls;
      readonly backends?: readonly BackendName[];
      readonly allowSoftwareWebGPU?: boolean;
      readonly cacheName?: string | null;
    }
  | {
      readonly type: 'generate';
      readonly jobId: number;
      readonly durationSeconds: number;
      readonly beatTimesSeconds: Float64Array;
      /** (frames × 73), transferred. */
      readonly motion: Float32Array;
      readonly seed: number;
      readonly seedIndex?: number;
    }
  | { readonly type: 'cancel'; readonly jobId: number }
  | { readonly type: 'check-fixture'; readonly requestId: number; readonly url: string }
  | { readonly type: 'close' };

export interface OpenedInfo {
  readonly backend: BackendReport;
  readonly skeleton: SkeletonDefinition;
  readonly fps: number;
  readonly seedNames: readonly string[];
  readonly modelOrigins: Readonly<Record<string, ModelOrigin>>;
  readonly modelVersion: string | number;
  /** Fetch + verify + session creation, milliseconds. */
  readonly loadMs: number;
}

export type FromWorker =
  | ({ readonly type: 'opened' } & OpenedInfo)
  | ({ readonly type: 'window'; readonly jobId: number } & WindowResult)
  | { readonly type: 'done'; readonly jobId: number }
  | { readonly type: 'closed' }
  | { readonly type: 'fixture'; readonly requestId: number; readonly differences: Record<string, number>; readonly tolerance: number }
  | { readonly type: 'error'; readonly jobId?: number; readonly requestId?: number; readonly message: string };
