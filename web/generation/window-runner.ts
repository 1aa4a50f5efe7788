// One generation window, BPS → RPS → trajectory, with the inputs built from the song
// (window.ts), feet in the capture's shape (motion/foot-shape.ts, when the spec says), then
// put on the floor (motion/grounding.ts). The engine runs it once per
// window for the dance; an edit runs it again on the windows the edit touches
// (edited-dance.ts), with some beat poses replaced and, on the window after an edit, the
// last seed-length of frames held to the old dance. Live mode (live-session.ts) runs the
// same pipeline on windows of the audio heard so far.
import type { HostTensor, ModelSession } from './onnx.ts';
import type { GenerationSpec, ModelName } from './spec.ts';
import type { SongFeatures, WindowTimings } from './engine.ts';
import type { ForwardKinematics } from '../motion/fk.ts';
import { footBones, shapeFeet, type FootBones } from '../motion/foot-shape.ts';
import { footPointIndices, groundFrames, holdStance } from '../motion/grounding.ts';
import { GaussianNoise, type NoiseSnapshot } from './prng.ts';
import { beatCapOf, beatsInWindow, fillBeatTokens, fillRepletionInput, fillWindowAudio, normalizeBones, pinKeyPoses, windowKeyFrames, type WindowGeometry } from './window.ts';

/** What a window produced: the poses it kept and the frames the dance shows. */
export interface WindowState {
  /** (T × bones × 3) normalized RPS output. */
  readonly poses: Float32Array;
  /**
   * (kept × joints × 3) world positions of the frames the window keeps (window 0 all,
   * later windows those after their seed), grounded and with planted feet held.
   */
  readonly positions: Float32Array;
  /** (3) root at the window's last frame on the same footing: the next window continues it. */
  readonly lastRoot: Float32Array;
  /** (K × bones × 3) BPS's own beat poses for this window's seed and noise, before any edit. */
  readonly beatPoses: Float32Array;
}

/** Where a window starts: the seed poses it continues and the frame before its first. */
export interface WindowStart {
  /** (T_S × bones × 3) the previous window's last frames (or the seed bank's). */
  readonly seedPoses: Float32Array;
  /** (3) root position at the frame before the window's first kept frame. */
  readonly lastRoot: Float32Array;
  /** (joints × 3) that frame as the dance shows it; none for window 0. */
  readonly lastFrame?: Float32Array;
}

/** A window's poses before its trajectory (WindowPipeline.poseWindow), and what placing it needs. */
export interface PosedWindow {
  /** (T × bones × 3) normalized RPS output, the feet shaped. */
  readonly poses: Float32Array;
  readonly first: boolean;
  readonly kept: number;
  readonly hold?: WindowState;
  readonly ownBeatPoses: Float32Array;
  /** When BPS began, RPS began, and RPS (with what follows it) ended. */
  readonly t0: number;
  readonly t1: number;
  readonly t2: number;
}

/** Replaces beat token poses (K × bones × 3, in place) after BPS ran on the window. */
export type BeatPoseEdit = (beatPoses: Float32Array, beats: readonly number[], start: WindowStart) => Promise<void>;

export interface RunOptions {
  readonly editBeats?: BeatPoseEdit;
  /**
   * Hold frames T − T_S … T − 1 to this state (the old dance there): RPS is given them as
   * known poses and they are kept exactly, and the frames before bend smoothly to meet them.
   * The next window's start is then exactly what it was, so it need not change.
   */
  readonly holdTail?: WindowState;
  /**
   * BPS's poses for this window's seed and noise, already computed (an edit's cache):
   * used instead of running BPS again (it gives the same poses for the same inputs).
   */
  readonly ownBeatPoses?: Float32Array;
  /**
   * Key frames (0..T−1, at or after the seed) whose given pose the window must pass through
   * exactly: a person's edited beats. RPS is free to stray from its key poses (the shipped
   * one stays 0.06–0.08 m off them); at these frames its output is bent onto the key pose
   * (window.ts `pinKeyPoses`) before the trajectory runs.
   */
  readonly pinFrames?: readonly number[];
}

const smoothstep = (x: number): number => x * x * (3 - 2 * x);

/**
 * The networks and the floor for one window whose inputs are given: the whole-song
 * runner below fills them from the song, live mode (live-session.ts) from the audio
 * heard so far.
 */
export class WindowPipeline {
  readonly g: WindowGeometry;
  readonly boneCount: number;
  protected readonly D: number;
  protected readonly audio: Float32Array;
  private readonly beatTokenFrames: BigInt64Array;
  private readonly beatMask: Float32Array;
  private readonly seedBeatMask: Float32Array;
  private readonly X: Float32Array;
  private readonly mask: Float32Array;
  private readonly fallback: Float32Array;
  private readonly feet: number[];
  /** Both feet's bones, when the spec asks for the capture's foot shape. */
  private readonly footBones: FootBones[] | null;

  constructor(
    readonly spec: GenerationSpec,
    private readonly sessions: Readonly<Record<ModelName, ModelSession>>,
    private readonly fk: ForwardKinematics,
    featureDim: number,
  ) {
    this.g = spec;
    this.D = featureDim;
    this.boneCount = spec.boneChildren.length;
    const T = spec.windowFrames;
    const K = spec.maxBeats;
    this.audio = new Float32Array(T * this.D);
    this.beatTokenFrames = new BigInt64Array(K);
    this.beatMask = new Float32Array(K);
    this.seedBeatMask = new Float32Array(K);
    this.X = new Float32Array(T * this.boneCount * 3);
    this.mask = new Float32Array(T);
    this.fallback = new Float32Array(this.boneCount * 3);
    this.feet = footPointIndices({ jointNames: spec.joints });
    this.footBones = spec.footShape ? footBones(spec.joints, spec.boneChildren, spec.boneLengths) : null;
  }

  /** The root joint's index in a frame of positions. */
  get rootJoint(): number {
    return this.fk.rootJoint;
  }

  /**
   * A live window: `audio` (T × D) features, `beats` inside it (0..T−1); `first` keeps
   * all T frames (the dance's first window), otherwise the T − T_S after the seed.
   */
  async runGiven(audio: Float32Array, beats: readonly number[], start: WindowStart, noise: { bps: Float32Array; rps: Float32Array }, first: boolean): Promise<{ state: WindowState; timings: WindowTimings }> {
    if (audio.length !== this.audio.length) throw new Error(`window audio must be ${this.spec.windowFrames} × ${this.D} values, got ${audio.length}`);
    this.audio.set(audio);
    const t0 = performance.now();
    const keys = windowKeyFrames(beats, this.spec.maxBeats, this.spec.keySubdivision ?? 1);
    const beatPoses = await this.bps(keys, start.seedPoses, noise.bps);
    const kept = this.spec.windowFrames - (first ? 0 : this.spec.seedFrames);
    return this.complete(t0, keys, beatPoses, start, noise.rps, first, kept);
  }

  /** BPS on the window audio in `this.audio`: normalized beat poses (K × bones × 3), a fresh array. */
  protected async bps(beats: readonly number[], seedPoses: Float32Array, bpsNoise: Float32Array): Promise<Float32Array> {
    const s = this.spec;
    const T = s.windowFrames;
    const K = s.maxBeats;
    const P = this.boneCount * 3;
    fillBeatTokens(beats, this.g, this.beatTokenFrames, this.beatMask, this.seedBeatMask);
    const { beat_poses: beatPoses } = await this.sessions.bps.run({
      audio: { data: this.audio, dims: [1, T, this.D] },
      beat_frames: { data: this.beatTokenFrames, dims: [1, K] },
      beat_mask: { data: this.beatMask, dims: [1, K] },
      seed_poses: { data: seedPoses, dims: [1, s.seedFrames, this.boneCount, 3] },
      seed_beat_mask: { data: this.seedBeatMask, dims: [1, K] },
      noise: { data: bpsNoise, dims: [1, K, s.noise.bps] },
    });
    normalizeBones(beatPoses, seedPoses.subarray((s.seedFrames - 1) * P));
    return beatPoses;
  }

  /**
   * RPS and trajectory after BPS (`this.audio` holds the window's features), then the
   * kept frames on the floor; `t0` is when the window's BPS began.
   */
  protected async complete(
    t0: number, beats: readonly number[], beatPoses: Float32Array, start: WindowStart, rpsNoise: Float32Array,
    first: boolean, kept: number, hold?: WindowState, ownBeatPoses: Float32Array = beatPoses,
    pinFrames: readonly number[] = [],
  ): Promise<{ state: WindowState; timings: WindowTimings }> {
    const posed = await this.poseWindow(t0, beats, beatPoses, start.seedPoses, rpsNoise, first, kept, hold, ownBeatPoses, pinFrames);
    const rootDisp = await this.trajectory(posed.poses);
    return this.placeWindow(posed, start, rootDisp, performance.now() - posed.t2);
  }

  /** The trajectory network on a window's poses (T × bones × 3): its root displacements (T × 3). */
  async trajectory(poses: Float32Array): Promise<Float32Array> {
    const { root_disp: rootDisp } = await this.sessions.traj.run({ poses: { data: poses, dims: [1, this.spec.windowFrames, this.boneCount, 3] } });
    return rootDisp;
  }

  /** RPS after BPS, the pins and the feet: the window's poses before its trajectory. */
  protected async poseWindow(
    t0: number, beats: readonly number[], beatPoses: Float32Array, seedPoses: Float32Array, rpsNoise: Float32Array,
    first: boolean, kept: number, hold?: WindowState, ownBeatPoses: Float32Array = beatPoses,
    pinFrames: readonly number[] = [],
  ): Promise<PosedWindow> {
    const s = this.spec;
    const T = s.windowFrames;
    const Ts = s.seedFrames;
    const P = this.boneCount * 3;
    fillRepletionInput(seedPoses, beats, beatPoses, this.boneCount, this.g, this.X, this.mask, s.keyStride ?? 1, pinFrames);
    const holdFrom = T - Ts;
    if (hold) {
      this.X.set(hold.poses.subarray(holdFrom * P), holdFrom * P);
      this.mask.fill(1, holdFrom);
    }
    const t1 = performance.now();
    const { poses_out: poses } = await this.sessions.rps.run({
      audio: { data: this.audio, dims: [1, T, this.D] },
      poses: { data: this.X, dims: [1, T, this.boneCount, 3] },
      pose_mask: { data: this.mask, dims: [1, T] },
      noise: { data: rpsNoise, dims: [1, T, s.noise.rps] },
    });
    this.fallback.set(seedPoses.subarray((Ts - 1) * P));
    normalizeBones(poses, this.fallback);
    // The first window keeps its seed frames (RPS's own output there): a pin may bend them;
    // later windows bend only their own frames, never the held tail.
    if (pinFrames.length > 0) pinKeyPoses(poses, beats, beatPoses, pinFrames, this.boneCount, first ? 0 : Ts, hold ? holdFrom : T);
    if (this.footBones && this.spec.footShape) shapeFeet(poses, this.boneCount, this.footBones, this.spec.footShape);
    if (hold) poses.set(hold.poses.subarray(holdFrom * P), holdFrom * P);
    return { poses, first, kept, hold, ownBeatPoses, t0, t1, t2: performance.now() };
  }

  /**
   * The window's root path from its trajectory (`rootDisp`, T × 3) and its kept frames on
   * the floor, continuing `start` (the frame before, and its root); `trajMs` as measured.
   */
  placeWindow(posed: PosedWindow, start: WindowStart, rootDisp: Float32Array, trajMs: number): { state: WindowState; timings: WindowTimings } {
    const s = this.spec;
    const T = s.windowFrames;
    const Ts = s.seedFrames;
    const { poses, first, kept, hold, ownBeatPoses, t0, t1, t2 } = posed;
    const holdFrom = T - Ts;
    // The first window keeps all its frames; later windows keep those after their seed.
    const root = new Float32Array(T * 3);
    const firstKept = first ? 0 : Ts;
    root.set(start.lastRoot, (firstKept === 0 ? 0 : firstKept - 1) * 3);
    for (let t = Math.max(firstKept, 1); t < T; t++) {
      for (let a = 0; a < 3; a++) root[t * 3 + a] = root[(t - 1) * 3 + a] + rootDisp[t * 3 + a];
    }
    const positions = this.placeOnFloor(first, start, poses, root, rootDisp, kept);
    if (hold) this.meetHeldTail(positions, hold, firstKept, holdFrom);
    return {
      state: { poses, positions, lastRoot: hold ? hold.lastRoot : root.subarray((T - 1) * 3), beatPoses: ownBeatPoses },
      timings: { bpsMs: t1 - t0, rpsMs: t2 - t1, trajMs },
    };
  }

  /**
   * Forward kinematics of the kept frames, each stood on the floor (eased in after a
   * join) and with planted feet held (motion/grounding.ts); `root` (T × 3) is moved to
   * the same footing at its last frame, where the next window continues.
   */
  private placeOnFloor(first: boolean, start: WindowStart, poses: Float32Array, root: Float32Array, rootDisp: Float32Array, kept: number): Float32Array {
    const s = this.spec;
    const T = s.windowFrames;
    const J = s.joints.length;
    const P = this.boneCount * 3;
    const firstKept = first ? 0 : s.seedFrames;
    // Holding planted feet steps from the frame before; a window after the first gets
    // it as a lead frame, so the frame indices work as in the whole dance.
    const lead = start.lastFrame ? 1 : 0;
    const frames = new Float32Array((lead + kept) * J * 3);
    if (start.lastFrame) frames.set(start.lastFrame);
    this.fk.apply(poses.subarray(firstKept * P), root.subarray(firstKept * 3), kept, frames, lead);
    // Height from the feet, not from the summed vertical displacements (they drift).
    const lastShift = groundFrames(frames, lead, kept, J, this.feet, !first);
    root[(T - 1) * 3 + 1] += lastShift;
    const [holdX, holdZ] = holdStance(
      frames, lead, kept, J, this.fk.rootJoint, this.feet,
      (f) => rootDisp[(f - lead + firstKept) * 3], (f) => rootDisp[(f - lead + firstKept) * 3 + 2], s.fps,
    );
    root[(T - 1) * 3] += holdX;
    root[(T - 1) * 3 + 2] += holdZ;
    return frames.subarray(lead * J * 3);
  }

  /**
   * Frames holdFrom … T − 1 become the held state's exactly; the frames before are moved
   * horizontally by a smoothstep ramp of the gap at holdFrom, so the path arrives there
   * (heights need no bend: each frame's own feet set it).
   */
  private meetHeldTail(positions: Float32Array, hold: WindowState, first: number, holdFrom: number): void {
    const J3 = this.spec.joints.length * 3;
    if (positions.length !== hold.positions.length) throw new Error('holdTail: the held window keeps a different number of frames');
    const at = (holdFrom - first) * J3 + this.fk.rootJoint * 3;
    const missX = hold.positions[at] - positions[at];
    const missZ = hold.positions[at + 2] - positions[at + 2];
    const span = holdFrom - first + 1;
    for (let t = 0; t < holdFrom - first; t++) {
      const w = smoothstep((t + 1) / span);
      for (let i = t * J3; i < (t + 1) * J3; i += 3) {
        positions[i] += missX * w;
        positions[i + 2] += missZ * w;
      }
    }
    positions.set(hold.positions.subarray((holdFrom - first) * J3), (holdFrom - first) * J3);
  }
}

/** Window k of a whole song: the inputs come from the song's features and beats. */
export class WindowRunner extends WindowPipeline {
  readonly totalFrames: number;

  constructor(
    spec: GenerationSpec,
    sessions: Readonly<Record<ModelName, ModelSession>>,
    fk: ForwardKinematics,
    private readonly features: SongFeatures,
    private readonly beatFrames: Int32Array,
    private readonly silence: Float32Array,
  ) {
    super(spec, sessions, fk, silence.length);
    this.totalFrames = features.motion.length / this.D;
  }

  /**
   * Key frames of window k (0..T−1), the BPS tokens in order: its beats, and with the
   * spec's keySubdivision 2 the frames half-way between them (window.ts keyFrames).
   */
  beats(k: number): number[] {
    return windowKeyFrames(this.musicBeats(k), this.spec.maxBeats, this.spec.keySubdivision ?? 1);
  }

  /** The music's beat frames inside window k (0..T−1): the key frames a person can edit. */
  musicBeats(k: number): number[] {
    const sub = this.spec.keySubdivision ?? 1;
    return beatsInWindow(this.beatFrames, k * this.g.hopFrames, { ...this.g, maxBeats: beatCapOf(this.g.maxBeats, sub) });
  }

  /** Draws window k's noise (BPS's, then RPS's) from the dance's stream position `at`. */
  noiseAt(at: NoiseSnapshot): { bps: Float32Array; rps: Float32Array } {
    const noise = GaussianNoise.resume(at);
    const bps = noise.fill(new Float32Array(this.spec.maxBeats * this.spec.noise.bps));
    const rps = noise.fill(new Float32Array(this.spec.windowFrames * this.spec.noise.rps));
    return { bps, rps };
  }

  /** BPS on window k: normalized beat poses (K × bones × 3), a fresh array. */
  async beatPoses(k: number, seedPoses: Float32Array, bpsNoise: Float32Array): Promise<Float32Array> {
    this.fillAudio(k);
    return this.bps(this.beats(k), seedPoses, bpsNoise);
  }

  /** Runs window k from `start` with its noise; returns what it kept and the timings. */
  async run(k: number, start: WindowStart, noise: { bps: Float32Array; rps: Float32Array }, options: RunOptions = {}): Promise<{ state: WindowState; timings: WindowTimings }> {
    const s = this.spec;
    const beats = this.beats(k);
    const t0 = performance.now();
    const beatPoses = options.ownBeatPoses ? options.ownBeatPoses.slice() : await this.beatPoses(k, start.seedPoses, noise.bps);
    const ownBeatPoses = options.editBeats ? beatPoses.slice() : beatPoses;
    if (options.editBeats) await options.editBeats(beatPoses, beats, start);
    // The window's audio again: BPS runs (its own, an edit's) fill it, a cached one does not.
    this.fillAudio(k);
    const first = k === 0 ? 0 : s.seedFrames;
    const kept = Math.min(s.windowFrames - first, this.totalFrames - (k * s.hopFrames + first));
    return this.complete(t0, beats, beatPoses, start, noise.rps, k === 0, kept, options.holdTail, ownBeatPoses, options.pinFrames);
  }

  /**
   * Window k's poses alone (BPS and RPS from `seedPoses`, no edit): its trajectory and floor
   * come after (`trajectory`, `placeWindow`), so that another worker can run the trajectory
   * while this one runs the next window's poses (edited-dance.ts).
   */
  async posesOf(k: number, seedPoses: Float32Array, noise: { bps: Float32Array; rps: Float32Array }): Promise<PosedWindow> {
    const s = this.spec;
    const beats = this.beats(k);
    const t0 = performance.now();
    const beatPoses = await this.beatPoses(k, seedPoses, noise.bps);
    const first = k === 0 ? 0 : s.seedFrames;
    const kept = Math.min(s.windowFrames - first, this.totalFrames - (k * s.hopFrames + first));
    return this.poseWindow(t0, beats, beatPoses, seedPoses, noise.rps, k === 0, kept);
  }

  private fillAudio(k: number): void {
    fillWindowAudio(this.features.motion, this.totalFrames, k * this.spec.hopFrames, this.silence, this.g, this.audio);
  }
}
