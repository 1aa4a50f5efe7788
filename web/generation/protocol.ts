// Messages between the app (client.ts) and the generation worker (generation.worker.ts).
import type { BackendName, BackendReport } from './onnx.ts';
import type { ModelFileUrls, ModelOrigin } from './model-store.ts';
import type { SkeletonDefinition } from '../motion/types.ts';
import type { WindowResult } from './engine.ts';
import type { DanceEdits } from './edits.ts';
import type { LiveWindowResult } from './live-session.ts';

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
      /** Beat edits to apply (unchecked: a link's); the worker checks them against the song. */
      readonly edits?: unknown;
      /** Keep the dance after it is done, for `edit` and `alternatives` (until `cancel`). */
      readonly editable?: boolean;
    }
  /** Stops a job, or frees a finished editable dance. */
  | { readonly type: 'cancel'; readonly jobId: number }
  /**
   * Start the trajectory worker (traj.worker.ts): the page is not processing a song. With
   * `load`, compile its runtime now too (the page is idle), not after the next first window.
   */
  | { readonly type: 'start-helpers'; readonly load: boolean }
  | { readonly type: 'edit'; readonly jobId: number; readonly requestId: number; readonly edits: DanceEdits }
  | { readonly type: 'alternatives'; readonly jobId: number; readonly requestId: number; readonly beatFrame: number; readonly drawSeeds: readonly number[] }
  | { readonly type: 'live-open'; readonly jobId: number; readonly seed: number; readonly seedIndex?: number }
  | {
      readonly type: 'live-window';
      readonly jobId: number;
      readonly requestId: number;
      readonly firstNewFrame: number;
      /** (T × 73) features, transferred; null: silence (the worker's silence row throughout). */
      readonly audio: Float32Array | null;
      readonly beats: Int32Array;
    }
  | { readonly type: 'live-close'; readonly jobId: number }
  | { readonly type: 'check-fixture'; readonly requestId: number; readonly url: string }
  | { readonly type: 'close' };

export interface OpenedInfo {
  readonly backend: BackendReport;
  readonly skeleton: SkeletonDefinition;
  readonly fps: number;
  /** Window geometry (frames): T, and the seed T_S each later window starts with. */
  readonly windowFrames: number;
  readonly seedFrames: number;
  readonly seedNames: readonly string[];
  readonly modelOrigins: Readonly<Record<string, ModelOrigin>>;
  readonly modelVersion: string | number;
  /** Fetch + verify + session creation, milliseconds. */
  readonly loadMs: number;
}

/** A job's dance as the worker opened it, posted before its first window. */
export interface DanceOpenedInfo {
  readonly jobId: number;
  /** Frames of the beats an edit may change. */
  readonly editableBeatFrames: Int32Array;
  /** The edits applied (checked), or none when they did not fit the song. */
  readonly edits: DanceEdits;
  /** Why the given edits were not applied, in words for the user; null when they were. */
  readonly editsError: string | null;
}

/** Positions (frames × joints × 3) of frames [startFrame, …) an edit rewrote. */
export interface EditedRange {
  readonly startFrame: number;
  readonly positions: Float32Array;
}

/**
 * The poses offered at a beat, each a `P`: bone vectors (bones × 3) where the dance is
 * edited (edited-dance.ts), joint positions for the page's thumbnails (AlternativesInfo).
 */
export interface BeatPoses<P> {
  readonly beatFrame: number;
  readonly window: number;
  /** What the dance shows at the beat now. */
  readonly current: P;
  /** BPS's own pose (the dance's noise draw): what the beat shows with no edit. */
  readonly generated: P;
  /** BPS with each of the asked draw seeds' noise, in order. */
  readonly draws: readonly P[];
  readonly mirror: P;
}

/** The same poses with another representation of each. */
export function mapBeatPoses<A, B>(poses: BeatPoses<A>, f: (pose: A) => B): BeatPoses<B> {
  return {
    beatFrame: poses.beatFrame,
    window: poses.window,
    current: f(poses.current),
    generated: f(poses.generated),
    draws: poses.draws.map(f),
    mirror: f(poses.mirror),
  };
}

/** Each pose as joint positions (joints × 3), standing on y = 0 above the origin. */
export interface AlternativesInfo extends BeatPoses<Float32Array> {
  /** The current pose as bone vectors (bones × 3): what a locked edit keeps. */
  readonly currentBones: Float32Array;
}

export type FromWorker =
  | ({ readonly type: 'opened' } & OpenedInfo)
  | ({ readonly type: 'dance-opened' } & DanceOpenedInfo)
  | { readonly type: 'edited'; readonly requestId: number; readonly ranges: readonly EditedRange[] }
  | ({ readonly type: 'alternatives'; readonly requestId: number } & AlternativesInfo)
  | ({ readonly type: 'window'; readonly jobId: number } & WindowResult)
  | { readonly type: 'done'; readonly jobId: number }
  | ({ readonly type: 'live-window'; readonly jobId: number; readonly requestId: number } & LiveWindowResult)
  | { readonly type: 'closed' }
  | { readonly type: 'fixture'; readonly requestId: number; readonly differences: Record<string, number>; readonly tolerance: number }
  | { readonly type: 'error'; readonly jobId?: number; readonly requestId?: number; readonly message: string };

/** The generation worker to its trajectory worker (traj.worker.ts). */
export type ToTrajectoryWorker =
  /** `warmUpRuns`: runs before 'ready' (more on an idle page: the engine's code tiers up then, not in the dance). */
  | { readonly type: 'open'; readonly bytes: Uint8Array; readonly dims: readonly number[]; readonly wasm: ArrayBuffer; readonly warmUpRuns: number }
  | { readonly type: 'run'; readonly id: number; readonly poses: Float32Array };

export type FromTrajectoryWorker =
  | { readonly type: 'ready' }
  | { readonly type: 'failed'; readonly message: string }
  | { readonly type: 'result'; readonly id: number; readonly rootDisp: Float32Array; readonly ms: number }
  | { readonly type: 'run-failed'; readonly id: number; readonly message: string };
