// What the app page needs from the modules it composes. The adapters in this folder
// (audio-service.ts, generation-service.ts, stage-service.ts) implement these over
// web/audio, web/generation and web/character + web/render; the page itself only sees
// these interfaces, so each part can be exercised on its own.
import type { DanceMotion, SkeletonDefinition } from '../motion/types.ts';
import type { KeypointCamera } from '../export/keypoints.ts';
import type { Object3D } from 'three';
import type { SongFeatures } from '../generation/engine.ts';
import type { DanceEdits } from '../generation/edits.ts';
import type { AlternativesInfo } from '../generation/protocol.ts';

export interface SongAnalysis {
  readonly durationSeconds: number;
  readonly tempoBpm: number;
  readonly beatTimesSeconds: Float32Array;
  /** What generation needs (the features pooled onto the 10 fps grid). */
  readonly features: SongFeatures;
  /** Documented conditions worth telling the user (silence, a very short song). */
  readonly warnings: readonly string[];
}

export interface SongAnalyzer {
  /** Starts the analysis worker and loads its code, so a song later needs no request. */
  prepare(): Promise<void>;
  /** Decodes the file's bytes in this browser (never uploaded). */
  decode(bytes: ArrayBuffer, fileName: string, signal: AbortSignal): Promise<AudioBuffer>;
  /** Analyses the decoded song in a Web Worker; `onProgress` gets 0..1. */
  analyze(buffer: AudioBuffer, signal: AbortSignal, onProgress: (fraction: number) => void): Promise<SongAnalysis>;
  dispose(): void;
}

export interface BackendInfo {
  readonly backend: 'webgpu' | 'wasm';
  /** Why WebGPU was not used, in plain words (absent when it runs on WebGPU). */
  readonly fallbackReason?: string;
}

export interface GenerationProgress {
  readonly windowsDone: number;
  readonly windowCount: number;
  /** The first dance frame the latest window filled in (frames before it are unchanged). */
  readonly startFrame: number;
}

/** A finished dance's editing side (web/generation edited-dance.ts, in the worker). */
export interface DanceEditing {
  /** Frames of the beats an edit may change. */
  readonly editableBeatFrames: Int32Array;
  /** The edits the dance was generated with (checked against the song). */
  readonly edits: DanceEdits;
  /** Why the requested edits were dropped (they do not fit the song), or null. */
  readonly editsError: string | null;
  /** Applies a whole edit list; resolves with the rewritten frame ranges, already in `motion`. */
  edit(edits: DanceEdits): Promise<readonly { startFrame: number; frameCount: number }[]>;
  alternatives(beatFrame: number, drawSeeds: readonly number[]): Promise<AlternativesInfo>;
}

export interface DanceStartOptions {
  readonly edits?: unknown;
  readonly editable?: boolean;
}

export interface DanceGenerationService {
  /** Loads the models and starts the runtime; the page calls it at load, so a song needs no request. */
  prepare(): Promise<BackendInfo>;
  /** The networks' skeleton, once the engine is up (every dance's motion has it). */
  skeleton(): Promise<SkeletonDefinition>;
  /**
   * Generates the dance for `analysis` with `seed`, streaming: `motion` is returned as
   * soon as its first window exists and keeps growing; `onProgress` follows each window;
   * `finished` settles when the whole song is done (or fails, or is aborted). With
   * `options.edits` (a list, or a link's raw ones) the dance is generated with them; with
   * `options.editable` it stays editable through `editing` until `signal` aborts.
   */
  start(analysis: SongAnalysis, seed: number, signal: AbortSignal, onProgress: (progress: GenerationProgress) => void, options?: DanceStartOptions):
    Promise<{ motion: DanceMotion; finished: Promise<void>; editing: DanceEditing }>;
  /**
   * Starts what makes later dances faster (the trajectory network's own worker); call it
   * while no song is being processed (it loads the runtime again). Idempotent.
   */
  startHelpers?(options?: { load?: boolean }): void;
  dispose(): void;
}

export type CharacterChoice = 'default' | 'stick' | 'rig';
export type CameraMode = 'orbit' | 'follow';

/** What a GLB export needs: a copy of the character and a way to pose it. */
export interface ExportRig {
  readonly root: Object3D;
  poseAt(timeSeconds: number): void;
  /** Frees the export's copy of the character. */
  dispose(): void;
}

export interface KeypointView {
  readonly camera: KeypointCamera;
  /** Maps a pose (joints × 3) from motion space into the camera's world, in place. */
  motionToWorld(pose: Float32Array): void;
  /**
   * In follow mode, where the dancer's centre (mid-hips, world) is now: the keypoint
   * camera then moves with the dancer as the view's does. Null in orbit mode.
   */
  readonly followCentre: readonly [number, number, number] | null;
  /** Motion joints whose midpoint is the dancer's centre (the hips). */
  readonly centreJoints: readonly [number, number];
}

export interface DanceStage {
  readonly canvas: HTMLCanvasElement;
  setMotion(motion: DanceMotion | null): void;
  /**
   * Builds the default dancer to these proportions now and draws it once, so that a first
   * song's dance (of this skeleton) needs neither the build nor the first draw's shader
   * compile (seconds on a software GPU) between its first window and Play.
   */
  prepareSkeleton(skeleton: SkeletonDefinition): void;
  /** Poses the character for this song time, moves the camera (follow mode), draws. */
  renderAt(timeSeconds: number): void;
  setCameraMode(mode: CameraMode): void;
  setCharacter(choice: CharacterChoice): void;
  /** Loads a user's .glb/.gltf/.vrm; resolves with a name to show, rejects with a plain message. */
  loadRig(file: File): Promise<string>;
  /** A copy of the character on screen, to pose for export (the view keeps its own). */
  exportRig(): Promise<ExportRig>;
  /** Called whenever the view changed by itself (the user orbited, the camera is settling). */
  setChangeListener(listener: () => void): void;
  /**
   * For 2D keypoints: the current camera (size in CSS pixels) and the map from motion
   * space into the world the camera sees (the character's scale and floor), in place.
   */
  keypointView(): Promise<KeypointView>;
  /** Draws the character on screen (a copy of it) in each pose (joints × 3) onto its canvas. */
  drawPoses(poses: readonly Float32Array[], canvases: readonly HTMLCanvasElement[]): Promise<void>;
  dispose(): void;
}
