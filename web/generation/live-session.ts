// Live mode's generation: the whole-song engine's window pipeline (window-runner.ts),
// fed one window at a time from the most recent audio. Each window is seeded by the
// previous one, as in a whole song: normally by its last 2 s (the window then starts 5 s
// after the previous one), but live mode may cut a window short, when the tempo changes
// or the music stops or starts, so that the dance follows at once; the next window then
// starts earlier and is seeded by the 2 s before the cut. The root path continues across,
// and every frame stands on the floor with planted feet held, as in a whole song
// (motion/grounding.ts): the new frames ease onto the floor from the frame shown before.
import type { GenerationEngine, WindowTimings } from './engine.ts';
import type { WindowPipeline, WindowStart } from './window-runner.ts';
import { featureDim } from './spec.ts';
import { GaussianNoise } from './prng.ts';

export interface LiveWindowRequest {
  /** Absolute motion frame (10 fps since listening started) of the first new frame. */
  readonly firstNewFrame: number;
  /** (T × 73) features of frames [windowStart(firstNewFrame), + T). */
  readonly audio: Float32Array;
  /** Beat frames inside the window (0..T−1), ascending. */
  readonly beats: readonly number[];
}

export interface LiveWindowResult {
  /** Absolute frame of positions' first frame. */
  readonly startFrame: number;
  readonly frameCount: number;
  /** (frameCount × joints × 3) world positions. */
  readonly positions: Float32Array;
  readonly timings: WindowTimings;
}

/** The previous window, as far as the next one needs it. */
interface PreviousWindow {
  /** Absolute frame of its frame 0 (its seed's first frame; for the first window, the seed bank's). */
  readonly start: number;
  /** Its window frame of positions' first frame: T_S. */
  readonly keptFrom: number;
  /** (T × bones × 3) its poses; the first window's with the seed bank's T_S poses in front. */
  readonly poses: Float32Array;
  /** (kept × joints × 3) the frames it showed, on the floor. */
  readonly positions: Float32Array;
  /** (joints × 3) the frame shown before its first kept one; none for the first window. */
  readonly frameBefore?: Float32Array;
}

export class LiveDanceSession {
  private readonly pipeline: WindowPipeline;
  private readonly seedPoses: Float32Array;
  private readonly seedRoot: Float32Array;
  private readonly bpsNoise: Float32Array;
  private readonly rpsNoise: Float32Array;
  private readonly noise: GaussianNoise;
  private previous: PreviousWindow | null = null;

  constructor(private readonly engine: GenerationEngine, seed: number, seedIndex: number) {
    const s = engine.spec;
    const entry = engine.seeds.seeds[seedIndex];
    if (!entry) throw new Error(`seedIndex ${seedIndex} is out of range: the seed bank has ${engine.seeds.seeds.length} seeds`);
    this.pipeline = engine.windowPipeline();
    this.seedPoses = Float32Array.from(entry.poses);
    this.seedRoot = new Float32Array([0, entry.rootHeightMetres, 0]);
    this.bpsNoise = new Float32Array(s.maxBeats * s.noise.bps);
    this.rpsNoise = new Float32Array(s.windowFrames * s.noise.rps);
    this.noise = new GaussianNoise(seed);
  }

  /** Frames per window (T), the seed (T_S): what a request's audio must cover. */
  get geometry(): { windowFrames: number; seedFrames: number; hopFrames: number } {
    const { windowFrames, seedFrames, hopFrames } = this.engine.spec;
    return { windowFrames, seedFrames, hopFrames };
  }

  /** Where a window whose new frames begin at `firstNewFrame` starts (its seed comes first, except in the first window). */
  windowStart(firstNewFrame: number): number {
    return this.previous === null ? firstNewFrame : firstNewFrame - this.engine.spec.seedFrames;
  }

  async window(request: LiveWindowRequest): Promise<LiveWindowResult> {
    const s = this.engine.spec;
    const T = s.windowFrames;
    const TS = s.seedFrames;
    if (request.audio.length !== T * featureDim(s.feature)) throw new Error(`live window: audio must be ${T} × 73 values, got ${request.audio.length}`);
    if (!Number.isInteger(request.firstNewFrame) || request.firstNewFrame < 0) throw new Error(`live window: firstNewFrame must be a frame ≥ 0, got ${request.firstNewFrame}`);
    const previous = this.previous;
    const start = previous ? this.startAfter(previous, request.firstNewFrame) : { seedPoses: this.seedPoses, lastRoot: this.seedRoot };
    this.noise.fill(this.bpsNoise);
    this.noise.fill(this.rpsNoise);
    const { state, timings } = await this.pipeline.runGiven(request.audio, request.beats, start, { bps: this.bpsNoise, rps: this.rpsNoise }, previous === null);
    // The first window keeps all its frames and starts at firstNewFrame; later ones keep those after the seed.
    const keptFrom = previous ? TS : 0;
    const windowStart = previous ? request.firstNewFrame - TS : request.firstNewFrame;
    if (previous) this.previous = { start: windowStart, keptFrom, poses: state.poses, positions: state.positions, frameBefore: start.lastFrame };
    else {
      // The first window continued the seed bank's poses: kept in front of its own, so a
      // cut may come before its 2 s are through (the music starting just after Listen),
      // seeded by the end of the seed bank's poses and the first window's frames so far.
      const P = s.boneChildren.length * 3;
      const poses = new Float32Array((TS + T) * P);
      poses.set(this.seedPoses.subarray(this.seedPoses.length - TS * P));
      poses.set(state.poses, TS * P);
      this.previous = { start: windowStart - TS, keptFrom: TS, poses, positions: state.positions };
    }
    return { startFrame: windowStart + keptFrom, frameCount: T - keptFrom, positions: state.positions.slice(), timings };
  }

  /**
   * The next window's start: the previous window's 2 s before the cut (its end when not
   * cut, or when generation fell behind and the cut lies past the previous window), the
   * frame shown just before the cut and its root (the root joint's place in that frame:
   * on the floor, with the feet held).
   */
  private startAfter(previous: PreviousWindow, firstNewFrame: number): WindowStart {
    const s = this.engine.spec;
    const T = s.windowFrames;
    const TS = s.seedFrames;
    const P = s.boneChildren.length * 3;
    const J3 = s.joints.length * 3;
    const cut = Math.max(TS, Math.min(previous.poses.length / P, firstNewFrame - previous.start));
    const shown = cut - 1 - previous.keptFrom;
    const lastFrame = shown >= 0 ? previous.positions.slice(shown * J3, (shown + 1) * J3) : previous.frameBefore;
    if (!lastFrame) throw new Error('live window: no frame before the cut (the first window is cut before its first frame)');
    const r = this.pipeline.rootJoint * 3;
    return {
      seedPoses: previous.poses.slice((cut - TS) * P, cut * P),
      lastRoot: lastFrame.slice(r, r + 3),
      lastFrame,
    };
  }
}
