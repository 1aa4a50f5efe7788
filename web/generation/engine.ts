// Whole-song generation: 7 s windows with a 5 s hop, each seeded with the last 2 s the
// previous window produced; per window BPS → RPS → trajectory; the horizontal root path
// continues across windows, every frame stands on the floor y = 0 and feet in contact are
// held still (motion/grounding.ts).
// Same engine in the generation worker and under Node (CLI, bench).
import type { DanceMotion, SkeletonDefinition } from '../motion/types.ts';
import { ForwardKinematics } from '../motion/fk.ts';
import { footPointIndices, groundFrames, holdStance } from '../motion/grounding.ts';
import { OnnxRuntime, type BackendReport, type HostTensor, type ModelSession, type RuntimeOptions } from './onnx.ts';
import { checkTensorList, featureDim, MODEL_NAMES, type GenerationSpec, type ModelName } from './spec.ts';
import type { LoadedModelSet } from './model-store.ts';
import type { SeedBank } from './seeds.ts';
import { GaussianNoise } from './prng.ts';
import {
  beatFramesOf, beatsInWindow, fillBeatTokens, fillRepletionInput, fillWindowAudio, normalizeBones, windowCount,
  type WindowGeometry,
} from './window.ts';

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
  readonly signal?: AbortSignal;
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
  private readonly feet: number[];
  private readonly rootJoint: number;
  private disposed = false;

  private constructor(
    readonly spec: GenerationSpec,
    readonly seeds: SeedBank,
    readonly backend: BackendReport,
    private readonly sessions: Readonly<Record<ModelName, ModelSession>>,
  ) {
    this.skeleton = skeletonOf(spec);
    this.fk = new ForwardKinematics(this.skeleton);
    this.feet = footPointIndices(this.skeleton);
    this.rootJoint = spec.parents.indexOf(-1);
  }

  /** Opens the verified model set on the best backend and checks each session's I/O. */
  static async create(models: LoadedModelSet, options: RuntimeOptions = {}): Promise<GenerationEngine> {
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
   * Generates the dance window by window into `motion` (from `createMotion`), yielding
   * each window as soon as its frames are written. Memory is bounded by the output
   * buffer: per-window inputs are scratch arrays reused by every window.
   */
  async *windows(features: SongFeatures, motion: DanceMotion, options: GenerateOptions = {}): AsyncGenerator<WindowResult> {
    if (this.disposed) throw new Error('GenerationEngine: already disposed');
    const s = this.spec;
    const g: WindowGeometry = s;
    const D = featureDim(s.feature);
    const bones = s.boneChildren.length;
    const P = bones * 3;
    const J3 = s.joints.length * 3;
    const totalFrames = features.motion.length / D;
    if (motion.positions.length !== totalFrames * J3) throw new Error('windows(): motion was not created for these features');
    const seed = options.seed ?? 0;
    if (!Number.isInteger(seed)) throw new Error(`seed must be an integer, got ${seed}`);
    const seedIndex = options.seedIndex ?? (((seed % this.seeds.seeds.length) + this.seeds.seeds.length) % this.seeds.seeds.length);
    const seedEntry = this.seeds.seeds[seedIndex];
    if (!seedEntry) throw new Error(`seedIndex ${seedIndex} is out of range: the seed bank has ${this.seeds.seeds.length} seeds (0..${this.seeds.seeds.length - 1})`);
    const silence = options.silenceFeatures ?? new Float32Array(D);
    if (silence.length !== D) throw new Error(`silenceFeatures must have ${D} values, got ${silence.length}`);

    const noise = new GaussianNoise(seed);
    const beatFrames = beatFramesOf(features.beatTimesSeconds, s.fps, totalFrames);
    const count = windowCount(totalFrames, g);
    const T = s.windowFrames;
    const K = s.maxBeats;
    // Scratch tensors, (1 × …) each, reused across windows.
    const audio = new Float32Array(T * D);
    const beatTokenFrames = new BigInt64Array(K);
    const beatMask = new Float32Array(K);
    const seedBeatMask = new Float32Array(K);
    const seedPoses = Float32Array.from(seedEntry.poses); // (T_S × bones × 3)
    const bpsNoise = new Float32Array(K * s.noise.bps);
    const rpsNoise = new Float32Array(T * s.noise.rps);
    const X = new Float32Array(T * P);
    const mask = new Float32Array(T);
    const root = new Float32Array(T * 3);
    const lastRoot = new Float32Array([0, seedEntry.rootHeightMetres, 0]);

    for (let k = 0; k < count; k++) {
      options.signal?.throwIfAborted();
      const start = k * s.hopFrames;
      fillWindowAudio(features.motion, totalFrames, start, silence, g, audio);
      const beats = beatsInWindow(beatFrames, start, g);
      fillBeatTokens(beats, g, beatTokenFrames, beatMask, seedBeatMask);
      noise.fill(bpsNoise);
      noise.fill(rpsNoise);

      const t0 = performance.now();
      const { beat_poses: beatPoses } = await this.sessions.bps.run({
        audio: { data: audio, dims: [1, T, D] },
        beat_frames: { data: beatTokenFrames, dims: [1, K] },
        beat_mask: { data: beatMask, dims: [1, K] },
        seed_poses: { data: seedPoses, dims: [1, s.seedFrames, bones, 3] },
        seed_beat_mask: { data: seedBeatMask, dims: [1, K] },
        noise: { data: bpsNoise, dims: [1, K, s.noise.bps] },
      });
      normalizeBones(beatPoses, seedPoses.subarray((s.seedFrames - 1) * P));
      fillRepletionInput(seedPoses, beats, beatPoses, bones, g, X, mask);
      const t1 = performance.now();
      const { poses_out: poses } = await this.sessions.rps.run({
        audio: { data: audio, dims: [1, T, D] },
        poses: { data: X, dims: [1, T, bones, 3] },
        pose_mask: { data: mask, dims: [1, T] },
        noise: { data: rpsNoise, dims: [1, T, s.noise.rps] },
      });
      normalizeBones(poses, seedPoses.subarray((s.seedFrames - 1) * P));
      const t2 = performance.now();
      const { root_disp: rootDisp } = await this.sessions.traj.run({ poses: { data: poses, dims: [1, T, bones, 3] } });
      const t3 = performance.now();

      // Window 0 keeps all its frames; later windows keep those after their seed.
      const first = k === 0 ? 0 : s.seedFrames;
      root.set(lastRoot, (first === 0 ? 0 : first - 1) * 3);
      for (let t = Math.max(first, 1); t < T; t++) {
        for (let a = 0; a < 3; a++) root[t * 3 + a] = root[(t - 1) * 3 + a] + rootDisp[t * 3 + a];
      }
      seedPoses.set(poses.subarray((T - s.seedFrames) * P, T * P));

      const startFrame = start + first;
      const kept = Math.min(T - first, totalFrames - startFrame);
      this.fk.apply(poses.subarray(first * P), root.subarray(first * 3), kept, motion.positions, startFrame);
      // Height from the feet, not from the summed vertical displacements (they drift).
      const lastShift = groundFrames(motion.positions, startFrame, kept, s.joints.length, this.feet, k > 0);
      root[(T - 1) * 3 + 1] += lastShift; // the next window continues from a grounded root
      const [holdX, holdZ] = holdStance(
        motion.positions, startFrame, kept, s.joints.length, this.rootJoint, this.feet,
        (f) => rootDisp[(f - start) * 3], (f) => rootDisp[(f - start) * 3 + 2], s.fps,
      );
      root[(T - 1) * 3] += holdX;
      root[(T - 1) * 3 + 2] += holdZ;
      lastRoot.set(root.subarray((T - 1) * 3, T * 3));
      motion.frameCount = startFrame + kept;
      motion.complete = k === count - 1;
      yield {
        index: k,
        windowCount: count,
        startFrame,
        frameCount: kept,
        positions: motion.positions.subarray(startFrame * J3, (startFrame + kept) * J3),
        timings: { bpsMs: t1 - t0, rpsMs: t2 - t1, trajMs: t3 - t2 },
      };
    }
  }

  /** Generates the whole dance at once (CLI, tests). */
  async generate(features: SongFeatures, options: GenerateOptions = {}): Promise<DanceMotion> {
    const motion = this.createMotion(features);
    for await (const _window of this.windows(features, motion, options)) {
      // Frames are written into `motion` as each window completes.
    }
    return motion;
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
