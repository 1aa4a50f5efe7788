// A dance that can be edited beat by beat. It generates the dance window by window (the
// base: what the seed alone gives) and keeps each window's poses, frames and noise
// position; an edit list then regenerates only the windows it touches:
//
// - an edited window runs BPS → RPS → trajectory again, from the seed it had, with the
//   edited beats' poses replaced; consecutive edited windows chain as generation does;
// - the window after the last edited one of such a run is re-seeded from it and holds
//   its last T_S frames to the base (window-runner.ts `holdTail`), so the window after
//   it starts from exactly the seed it had: every frame past it stays bit-identical.
//
// A run's result depends only on the base and the edits inside it, so applying edits
// one at a time (the app) and all at once (the CLI, a link) give the same dance.
import type { BeatPoses } from './protocol.ts';
import type { DanceMotion } from '../motion/types.ts';
import type { NoiseSnapshot } from './prng.ts';
import { GaussianNoise } from './prng.ts';
import type { SeedEntry } from './seeds.ts';
import { checkEdits, dequantizePose, ownerWindow, type BeatEdit, type DanceEdits } from './edits.ts';
import { mirrorBoneMap, mirrorPose } from './mirror.ts';
import { normalizeBones, windowCount } from './window.ts';
import type { PosedWindow, WindowRunner, WindowStart, WindowState } from './window-runner.ts';
import type { RemoteTrajectory, WindowResult, WindowTimings } from './engine.ts';

/** Frames [startFrame, startFrame + frameCount) of the dance that an edit rewrote. */
export interface FrameRange {
  readonly startFrame: number;
  readonly frameCount: number;
}

/** The poses offered at a beat, as bone vectors (bones × 3) each. */
export type BeatAlternatives = BeatPoses<Float32Array>;

/** BPS results kept for edits: the app asks for a beat's draws, then applies one of them. */
const BPS_CACHE_ENTRIES = 256;

interface CachedBeatPoses {
  /** The seed poses BPS was given: an entry holds only while the window's seed is the same. */
  readonly seed: Float32Array;
  readonly poses: Float32Array;
}

const sameValues = (a: Float32Array, b: Float32Array): boolean => {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
};

interface Run {
  readonly from: number;
  readonly to: number;
  readonly holdTail: boolean;
  readonly key: string;
}

export class EditableDance {
  readonly windowCount: number;
  private readonly base: WindowState[] = [];
  private readonly noise: NoiseSnapshot[] = [];
  private readonly edited = new Map<number, WindowState>();
  private runs = new Map<string, Run>();
  private edits: DanceEdits = [];
  private readonly mirrorMap: Int32Array;
  /**
   * BPS's beat poses by window and noise ('own' or a draw seed), for the seed they were
   * computed from (the unedited dance's own are in `base`). BPS is deterministic, so a hit
   * gives exactly what running it again would: an edit after the alternatives were shown
   * reruns BPS only where its seed changed.
   */
  private readonly bpsCache = new Map<string, CachedBeatPoses>();
  /** Beats whose pose an edit may replace: BPS tokens after the opening seed. */
  readonly editableBeatFrames: ReadonlySet<number>;

  constructor(
    private readonly runner: WindowRunner,
    readonly motion: DanceMotion,
    readonly seed: number,
    private readonly seedEntry: SeedEntry,
    private readonly remoteTrajectory?: RemoteTrajectory,
  ) {
    const g = runner.g;
    this.windowCount = windowCount(runner.totalFrames, g);
    const editable = new Set<number>();
    for (let k = 0; k < this.windowCount; k++) {
      for (const f of runner.musicBeats(k)) {
        const frame = k * g.hopFrames + f;
        if (f >= g.seedFrames && frame < runner.totalFrames && ownerWindow(frame, g) === k) editable.add(frame);
      }
    }
    this.editableBeatFrames = editable;
    this.mirrorMap = mirrorBoneMap({ ...runner.spec, jointNames: runner.spec.joints });
  }

  get currentEdits(): DanceEdits {
    return this.edits;
  }

  /** Checks raw edits (a file, a link) against this song: see edits.ts `checkEdits`. */
  check(edits: unknown, where?: string): DanceEdits {
    return checkEdits(edits, this.editableBeatFrames, this.runner.g, this.runner.boneCount * 3, where);
  }

  /**
   * Generates the dance into `motion` with `edits` applied, yielding each stretch of
   * frames as soon as it is final (a window, or an edited run once its last window is).
   */
  async *generate(edits: DanceEdits = [], signal?: AbortSignal): AsyncGenerator<WindowResult> {
    const s = this.runner.spec;
    const stream = new GaussianNoise(this.seed);
    this.edits = edits;
    const runs = this.planRuns(edits);
    if (runs.size === 0 && this.remoteTrajectory) {
      yield* this.generateOverlapped(this.remoteTrajectory, stream, signal);
      this.runs = runs;
      return;
    }
    const runEnds = new Map([...runs.values()].map((r) => [r.to, r]));
    const inRun = (k: number): boolean => [...runs.values()].some((r) => k >= r.from && k <= r.to);
    let pendingFrom = 0;
    for (let k = 0; k < this.windowCount; k++) {
      signal?.throwIfAborted();
      this.noise.push(stream.snapshot());
      const noise = { bps: stream.fill(new Float32Array(s.maxBeats * s.noise.bps)), rps: stream.fill(new Float32Array(s.windowFrames * s.noise.rps)) };
      const { state, timings } = await this.runner.run(k, this.startOf(k, (j) => this.base[j]), noise);
      this.base.push(state);
      const run = runEnds.get(k);
      if (run) await this.computeRun(run);
      if (!inRun(k) || run) {
        const result = this.emitThrough(run ? run.from : k, k, pendingFrom, timings);
        pendingFrom = result.startFrame + result.frameCount;
        yield result;
      }
    }
    this.runs = runs;
  }

  /**
   * `generate` without edits, each window's trajectory run by `remote` (while it is ready)
   * as this worker runs the next window's BPS and RPS: the windows, their noise draws and
   * their results are those of the loop above, in the same order; only the trajectory of
   * window k and the poses of window k + 1 overlap in time. Window k is yielded once it is
   * placed, after window k + 1's poses.
   */
  private async *generateOverlapped(remote: RemoteTrajectory, stream: GaussianNoise, signal?: AbortSignal): AsyncGenerator<WindowResult> {
    const s = this.runner.spec;
    const P = this.runner.boneCount * 3;
    const T = s.windowFrames;
    let pendingFrom = 0;
    // Window k placed: its state joins the base and its frames are yielded.
    const finish = (k: number, state: WindowState, timings: WindowTimings): WindowResult => {
      this.base.push(state);
      const result = this.emitThrough(k, k, pendingFrom, timings);
      pendingFrom = result.startFrame + result.frameCount;
      return result;
    };
    let waiting: { k: number; posed: PosedWindow; trajectory: Promise<{ rootDisp: Float32Array; ms: number } | null> } | null = null;
    // Window k's trajectory from the remote run, or (it failed: a lost worker) run here now.
    const placeWaiting = async (w: NonNullable<typeof waiting>): Promise<WindowResult> => {
      const t = performance.now();
      const remoteRun = await w.trajectory;
      const rootDisp = remoteRun?.rootDisp ?? (await this.runner.trajectory(w.posed.poses));
      const { state, timings } = this.runner.placeWindow(w.posed, this.startOf(w.k, (j) => this.base[j]), rootDisp, remoteRun?.ms ?? performance.now() - t);
      return finish(w.k, state, timings);
    };
    let seedPoses = this.seedEntry.poses;
    for (let k = 0; k < this.windowCount; k++) {
      signal?.throwIfAborted();
      this.noise.push(stream.snapshot());
      const noise = { bps: stream.fill(new Float32Array(s.maxBeats * s.noise.bps)), rps: stream.fill(new Float32Array(s.windowFrames * s.noise.rps)) };
      const posed = await this.runner.posesOf(k, seedPoses, noise);
      seedPoses = posed.poses.subarray((T - s.seedFrames) * P);
      if (waiting) {
        yield await placeWaiting(waiting);
        waiting = null;
        signal?.throwIfAborted();
      }
      if (remote.ready) {
        // A copy goes (transferred): the poses stay this window's state.
        waiting = { k, posed, trajectory: remote.run(posed.poses.slice()).catch(() => null) };
      } else {
        const t = performance.now();
        const rootDisp = await this.runner.trajectory(posed.poses);
        const { state, timings } = this.runner.placeWindow(posed, this.startOf(k, (j) => this.base[j]), rootDisp, performance.now() - t);
        yield finish(k, state, timings);
      }
    }
    if (waiting) yield await placeWaiting(waiting);
  }

  /** Windows from..k written into the motion; its frames from `pendingFrom` to k's last kept one as a result. */
  private emitThrough(from: number, k: number, pendingFrom: number, timings: WindowTimings): WindowResult {
    const J3 = this.runner.spec.joints.length * 3;
    for (let j = from; j <= k; j++) this.writeWindow(j);
    const end = this.keptRange(k);
    const frameCount = end.startFrame + end.frameCount - pendingFrom;
    const endFrame = pendingFrom + frameCount;
    this.motion.frameCount = endFrame;
    this.motion.complete = k === this.windowCount - 1;
    return { index: k, windowCount: this.windowCount, startFrame: pendingFrom, frameCount, positions: this.motion.positions.subarray(pendingFrom * J3, endFrame * J3), timings };
  }

  /** Applies a whole new edit list; regenerates only the runs that changed. */
  async setEdits(edits: DanceEdits): Promise<FrameRange[]> {
    if (this.base.length < this.windowCount) throw new Error('EditableDance: the dance is still being generated; edit it once it is complete');
    const next = this.planRuns(edits);
    this.edits = edits;
    const touched = new Set<number>();
    for (const [key, run] of this.runs) {
      if (next.has(key)) continue;
      for (let k = run.from; k <= run.to; k++) {
        this.edited.delete(k);
        touched.add(k);
      }
    }
    for (const [key, run] of next) {
      if (this.runs.has(key)) continue;
      await this.computeRun(run);
      for (let k = run.from; k <= run.to; k++) touched.add(k);
    }
    this.runs = next;
    const windows = [...touched].sort((a, b) => a - b);
    for (const k of windows) this.writeWindow(k);
    return windows.map((k) => this.keptRange(k));
  }

  /** The current pose at a beat, the BPS poses of other noise draws, and the mirror. */
  async alternatives(beatFrame: number, drawSeeds: readonly number[]): Promise<BeatAlternatives> {
    if (!this.editableBeatFrames.has(beatFrame)) throw new Error(`frame ${beatFrame} holds no editable beat`);
    const g = this.runner.g;
    const P = this.runner.boneCount * 3;
    const k = ownerWindow(beatFrame, g);
    const token = this.runner.beats(k).indexOf(beatFrame - k * g.hopFrames);
    const start = this.startOf(k, (j) => this.stateOf(j));
    const own = await this.ownBeatPoses(k, start.seedPoses);
    const pick = (poses: Float32Array): Float32Array => poses.slice(token * P, (token + 1) * P);
    const draws: Float32Array[] = [];
    for (const d of drawSeeds) draws.push(pick(await this.drawBeatPoses(k, start.seedPoses, d)));
    const state = this.stateOf(k);
    const rel = beatFrame - k * g.hopFrames;
    return {
      beatFrame,
      window: k,
      current: state.poses.slice(rel * P, (rel + 1) * P),
      generated: pick(own),
      draws,
      mirror: mirrorPose(pick(own), { ...this.runner.spec, jointNames: this.runner.spec.joints }, this.mirrorMap),
    };
  }

  private drawNoise(drawSeed: number): Float32Array {
    return new GaussianNoise(drawSeed).fill(new Float32Array(this.runner.spec.maxBeats * this.runner.spec.noise.bps));
  }

  /** BPS on window k from `seedPoses` with the dance's own noise (cached; do not modify the result). */
  private ownBeatPoses(k: number, seedPoses: Float32Array): Promise<Float32Array> {
    const base = this.base[k];
    if (base && sameValues(this.startOf(k, (j) => this.base[j]).seedPoses, seedPoses)) return Promise.resolve(base.beatPoses);
    return this.cachedBeatPoses(`${k}:own`, seedPoses, () => this.runner.beatPoses(k, seedPoses, this.runner.noiseAt(this.noise[k]).bps));
  }

  /** BPS on window k from `seedPoses` with another noise draw (cached; do not modify the result). */
  private drawBeatPoses(k: number, seedPoses: Float32Array, drawSeed: number): Promise<Float32Array> {
    return this.cachedBeatPoses(`${k}:${drawSeed}`, seedPoses, () => this.runner.beatPoses(k, seedPoses, this.drawNoise(drawSeed)));
  }

  private async cachedBeatPoses(key: string, seedPoses: Float32Array, compute: () => Promise<Float32Array>): Promise<Float32Array> {
    const hit = this.bpsCache.get(key);
    if (hit && sameValues(hit.seed, seedPoses)) return hit.poses;
    const poses = await compute();
    this.remember(key, seedPoses, poses);
    return poses;
  }

  private remember(key: string, seedPoses: Float32Array, poses: Float32Array): void {
    this.bpsCache.delete(key);  // re-inserted last: the oldest entry goes first
    if (this.bpsCache.size >= BPS_CACHE_ENTRIES) this.bpsCache.delete(this.bpsCache.keys().next().value as string);
    this.bpsCache.set(key, { seed: seedPoses.slice(), poses });
  }

  private stateOf(k: number): WindowState {
    return this.edited.get(k) ?? this.base[k];
  }

  private startOf(k: number, state: (j: number) => WindowState): WindowStart {
    const s = this.runner.spec;
    const T = s.windowFrames;
    const P = this.runner.boneCount * 3;
    if (k === 0) return { seedPoses: this.seedEntry.poses, lastRoot: new Float32Array([0, this.seedEntry.rootHeightMetres, 0]) };
    const prev = state(k - 1);
    const J3 = s.joints.length * 3;
    return {
      seedPoses: prev.poses.subarray((T - s.seedFrames) * P),
      lastRoot: prev.lastRoot,
      lastFrame: prev.positions.subarray(prev.positions.length - J3),
    };
  }

  private keptRange(k: number): FrameRange {
    const g = this.runner.g;
    const startFrame = k === 0 ? 0 : k * g.hopFrames + g.seedFrames;
    const end = Math.min(k * g.hopFrames + g.windowFrames, this.runner.totalFrames);
    return { startFrame, frameCount: end - startFrame };
  }

  private writeWindow(k: number): void {
    const { startFrame } = this.keptRange(k);
    this.motion.positions.set(this.stateOf(k).positions, startFrame * this.runner.spec.joints.length * 3);
  }

  /** Runs of windows to regenerate: edited windows in a row, then the one after. */
  private planRuns(edits: DanceEdits): Map<string, Run> {
    const byWindow = new Map<number, BeatEdit[]>();
    for (const e of edits) byWindow.set(e.window, [...(byWindow.get(e.window) ?? []), e]);
    const windows = [...byWindow.keys()].sort((a, b) => a - b);
    const runs = new Map<string, Run>();
    for (let i = 0; i < windows.length; ) {
      const from = windows[i];
      let to = from;
      while (i < windows.length && windows[i] === to) {
        i++;
        to++;
      }
      // `to` is now the first window after the edited ones: re-seeded, held to the base.
      const holdTail = to < this.windowCount - 1;
      to = Math.min(to, this.windowCount - 1);
      const inside = edits.filter((e) => e.window >= from && e.window <= to);
      const key = JSON.stringify([from, to, holdTail, inside.map((e) => [e.beatFrame, e.choice])]);
      runs.set(key, { from, to, holdTail, key });
    }
    return runs;
  }

  private async computeRun(run: Run): Promise<void> {
    const g = this.runner.g;
    const P = this.runner.boneCount * 3;
    for (let k = run.from; k <= run.to; k++) {
      const mine = this.edits.filter((e) => e.window === k);
      const hold = run.holdTail && k === run.to;
      const start = this.startOf(k, (j) => this.stateOf(j));
      const { state } = await this.runner.run(k, start, this.runner.noiseAt(this.noise[k]), {
        holdTail: hold ? this.base[k] : undefined,
        ownBeatPoses: await this.ownBeatPoses(k, start.seedPoses),
        pinFrames: mine.map((e) => e.beatFrame - k * g.hopFrames),
        editBeats: mine.length === 0 ? undefined : async (beatPoses, beats, start) => {
          const own = beatPoses.slice();
          for (const e of mine) {
            const token = beats.indexOf(e.beatFrame - k * g.hopFrames);
            if (token < 0) throw new Error(`edit at frame ${e.beatFrame}: window ${k} has no beat token there`);
            const c = e.choice;
            let pose: Float32Array;
            if (c === 'mirror') pose = mirrorPose(own.subarray(token * P, (token + 1) * P), { ...this.runner.spec, jointNames: this.runner.spec.joints }, this.mirrorMap);
            else if ('drawSeed' in c) pose = (await this.drawBeatPoses(k, start.seedPoses, c.drawSeed)).subarray(token * P, (token + 1) * P);
            else {
              pose = dequantizePose(c.pose);
              normalizeBones(pose, own.subarray(token * P, (token + 1) * P));
            }
            beatPoses.set(pose, token * P);
          }
        },
      });
      this.edited.set(k, state);
    }
  }
}
