// Whole-song generation: 7 s windows with a 5 s hop, each seeded with the last 2 s the
// previous window produced; per window BPS → RPS → trajectory; the horizontal root path
// continues across windows, every frame stands on the floor y = 0 and feet in contact are
// held still (motion/grounding.ts).
// Same engine in the generation worker and under Node (CLI, bench).
import type { DanceMotion, SkeletonDefinition } from '../motion/types.ts';
import { ForwardKinematics } from '../motion/fk.ts';
import { footPointIndices, groundFrames } from '../motion/grounding.ts';
import { OnnxRuntime, type BackendReport, type HostTensor, type ModelSession, type RuntimeOptions } from './onnx.ts';
import { checkTensorList, featureDim, MODEL_NAMES, type GenerationSpec, type ModelName } from './spec.ts';
import type { LoadedModelSet, ModelSetLoad } from './model-store.ts';
import type { SeedBank } from './seeds.ts';
import { beatFramesOf } from './window.ts';
import { WindowPipeline, WindowRunner } from './window-runner.ts';
import { EditableDance } from './edited-dance.ts';
import { buildTempoWarp, warpBeatFrames, warpRows } from './tempo-warp.ts';
import { TempoWarpedDance, type DanceEditing } from './warped-dance.ts';

/** What generation needs from the audio analysis (web/audio `analyzeSamples`). */
export interface SongFeatures {
  readonly durationSeconds: number;
  readonly beatTimesSeconds: ArrayLike<number>;
  /** (motionFrames × 73) raw features pooled onto the 10 fps motion grid. */
  readonly motion: Float32Array;
}

export interface GenerateOptions {
  /** Noise seed (32-bit integer): same song + same seed = same dance. Default 0. */
  readonly seed?: number;
  /** Seed-bank entry for window 0; default `seed` modulo the bank size. */
  readonly seedIndex?: number;
  /** The feature row (73) of silence, used to pad the last window; default zeros. */
  readonly silenceFeatures?: Float32Array;
  /** Beat edits (edits.ts), checked against the song; default none. */
  readonly edits?: unknown;
  readonly signal?: AbortSignal;
  /**
   * The trajectory network elsewhere (another worker, traj.worker.ts): while it is ready,
   * a window's trajectory runs there while this engine runs the next window's BPS and RPS.
   * The same dance either way (the same runtime build and graph).
   */
  readonly trajectory?: RemoteTrajectory;
}

/** The trajectory network run elsewhere: root displacements (T × 3) of a window's poses (T × bones × 3). */
export interface RemoteTrajectory {
  readonly ready: boolean;
  run(poses: Float32Array): Promise<{ rootDisp: Float32Array; ms: number }>;
}

export interface WindowTimings {
  readonly bpsMs: number;
  readonly rpsMs: number;
  readonly trajMs: number;
}

/** One window's contribution: frames [startFrame, startFrame + frameCount) of the dance. */
export interface WindowResult {
  readonly index: number;
  readonly windowCount: number;
  readonly startFrame: number;
  readonly frameCount: number;
  /** (frameCount × joints × 3) world positions, a view into the dance's buffer. */
  readonly positions: Float32Array;
  readonly timings: WindowTimings;
}

export function skeletonOf(spec: GenerationSpec): SkeletonDefinition {
  return {
    jointNames: spec.joints,
    parents: spec.parents,
    boneChildren: spec.boneChildren,
    boneLengthsMetres: spec.boneLengths,
  };
}

/** Zero-filled inputs of the right shapes, used to check that a backend runs each model. */
function warmupFeeds(spec: GenerationSpec, name: ModelName): Record<string, HostTensor> {
  const feeds: Record<string, HostTensor> = {};
  for (const input of spec.models[name].inputs) {
    const dims = input.shape.map((d) => (typeof d === 'string' ? 1 : d));
    const size = dims.reduce((a, b) => a * b, 1);
    feeds[input.name] = { data: input.dtype === 'int64' ? new BigInt64Array(size) : new Float32Array(size), dims };
  }
  return feeds;
}

export class GenerationEngine {
  readonly skeleton: SkeletonDefinition;
  private readonly fk: ForwardKinematics;
  private disposed = false;

  private constructor(
    readonly spec: GenerationSpec,
    readonly seeds: SeedBank,
    readonly backend: BackendReport,
    private readonly sessions: Readonly<Record<ModelName, ModelSession>>,
  ) {
    this.skeleton = skeletonOf(spec);
    this.fk = new ForwardKinematics(this.skeleton);
  }

  /**
   * Opens the verified model set on the best backend and checks each session's I/O. Given a
   * set still loading (startModelSet), the runtime starts and each session is created as
   * soon as its network is in.
   */
  static async create(models: LoadedModelSet | ModelSetLoad, options: RuntimeOptions = {}): Promise<GenerationEngine> {
    const { spec } = models;
    const { runtime, sessions } = await OnnxRuntime.open(
      MODEL_NAMES.map((name) => {
        const entry = spec.models[name];
        return {
          label: entry.file,
          bytes: models.bytes[name],
          warmup: warmupFeeds(spec, name),
          verify: (session: ModelSession) => {
            checkTensorList(entry.file, `models.${name}.inputs (the ONNX graph)`, entry.inputs, session.inputs);
            checkTensorList(entry.file, `models.${name}.outputs (the ONNX graph)`, entry.outputs, session.outputs);
          },
        };
      }),
      options,
    );
    const byName = {} as Record<ModelName, ModelSession>;
    MODEL_NAMES.forEach((name, i) => {
      byName[name] = sessions[i];
    });
    return new GenerationEngine(spec, models.seeds, runtime.report, byName);
  }

  /** An empty dance for `features`, to be filled by `windows()`. */
  createMotion(features: SongFeatures): DanceMotion {
    const D = featureDim(this.spec.feature);
    if (features.motion.length % D !== 0) {
      throw new Error(`Song features: motion has ${features.motion.length} values, not a multiple of ${D} per frame`);
    }
    const frames = features.motion.length / D;
    return {
      skeleton: this.skeleton,
      fps: this.spec.fps,
      positions: new Float32Array(frames * this.spec.joints.length * 3),
      frameCount: 0,
      complete: false,
      beatTimesSeconds: Float32Array.from(features.beatTimesSeconds),
      durationSeconds: features.durationSeconds,
      floorY: 0,
    };
  }

  /**
   * A dance of `features` that can be generated and then edited (edited-dance.ts): it
   * keeps each window's poses and frames. `motion` comes from `createMotion`.
   */
  openDance(features: SongFeatures, motion: DanceMotion, options: GenerateOptions = {}): DanceEditing {
    if (this.disposed) throw new Error('GenerationEngine: already disposed');
    const s = this.spec;
    const D = featureDim(s.feature);
    const totalFrames = features.motion.length / D;
    if (motion.positions.length !== totalFrames * s.joints.length * 3) throw new Error('windows(): motion was not created for these features');
    const seed = options.seed ?? 0;
    if (!Number.isInteger(seed)) throw new Error(`seed must be an integer, got ${seed}`);
    const bank = this.seeds.seeds.length;
    const seedIndex = options.seedIndex ?? (((seed % bank) + bank) % bank);
    const seedEntry = this.seeds.seeds[seedIndex];
    if (!seedEntry) throw new Error(`seedIndex ${seedIndex} is out of range: the seed bank has ${bank} seeds (0..${bank - 1})`);
    const silence = options.silenceFeatures ?? new Float32Array(D);
    if (silence.length !== D) throw new Error(`silenceFeatures must have ${D} values, got ${silence.length}`);
    const beatFrames = beatFramesOf(features.beatTimesSeconds, s.fps, totalFrames);
    if (s.tempoWarp) {
      const warp = buildTempoWarp(beatFrames, totalFrames, s.fps, s.tempoWarp);
      const warpedBeats = warpBeatFrames(beatFrames, warp);
      if (!warp.identity && warpedBeats.length === beatFrames.length) {
        const warped: SongFeatures = { durationSeconds: warp.warpedFrames / s.fps, beatTimesSeconds: Float32Array.from(warpedBeats, (f) => f / s.fps), motion: warpRows(features.motion, D, warp) };
        const runner = new WindowRunner(s, this.sessions, this.fk, warped, warpedBeats, silence);
        const inner = new EditableDance(runner, this.createMotion(warped), seed, seedEntry, options.trajectory);
        return new TempoWarpedDance(inner, motion, warp, beatFrames, warpedBeats, s, s.boneChildren.length * 3);
      }
      // r = 1 throughout (a song at the reference tempo), or two beats on one warped frame: no warp.
    }
    const runner = new WindowRunner(s, this.sessions, this.fk, features, beatFrames, silence);
    return new EditableDance(runner, motion, seed, seedEntry, options.trajectory);
  }

  /**
   * Generates the dance window by window into `motion` (from `createMotion`), yielding
   * each window as soon as its frames are written; with `options.edits`, an edited run
   * of windows is yielded once its last window is done.
   */
  async *windows(features: SongFeatures, motion: DanceMotion, options: GenerateOptions = {}): AsyncGenerator<WindowResult> {
    const dance = this.openDance(features, motion, options);
    const edits = options.edits === undefined ? [] : dance.check(options.edits);
    yield* dance.generate(edits, options.signal);
  }

  /** The window pipeline alone, for windows whose inputs are given (live mode, live-session.ts). */
  windowPipeline(): WindowPipeline {
    if (this.disposed) throw new Error('GenerationEngine: already disposed');
    return new WindowPipeline(this.spec, this.sessions, this.fk, featureDim(this.spec.feature));
  }

  /** Generates the whole dance at once (CLI, tests). */
  async generate(features: SongFeatures, options: GenerateOptions = {}): Promise<DanceMotion> {
    const motion = this.createMotion(features);
    for await (const _window of this.windows(features, motion, options)) {
      // Frames are written into `motion` as each window completes.
    }
    return motion;
  }

  /**
   * One pose (bones × 3 unit vectors) as joint positions (joints × 3), standing on the
   * floor as the dance's frames do: root above the origin, lowest foot point at y = 0.
   */
  standingPose(bones: Float32Array): Float32Array {
    const J = this.spec.joints.length;
    const out = new Float32Array(J * 3);
    this.fk.apply(bones, new Float32Array(3), 1, out);
    groundFrames(out, 0, 1, J, footPointIndices(this.skeleton), false);
    return out;
  }

  /** Runs one network directly (parity checks against the exported fixture). */
  async runNetwork(name: ModelName, feeds: Readonly<Record<string, HostTensor>>): Promise<Record<string, Float32Array>> {
    if (this.disposed) throw new Error('GenerationEngine: already disposed');
    return this.sessions[name].run(feeds);
  }

  async dispose(): Promise<void> {
    if (this.disposed) return;
    this.disposed = true;
    await Promise.all(Object.values(this.sessions).map((s) => s.dispose()));
  }
}
