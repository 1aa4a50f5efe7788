// Live mode's window planner: when to ask the generation worker for the next window,
// from which frame, with which features and beats. Pure (no DOM, no workers), so it is
// unit-tested under Node.
//
// The dance's timeline is the live clock (10 fps frames since listening started). A
// window is asked for LEAD ahead of where its new frames begin, so they are on screen
// before their time. Features exist up to ~0.6 s ago (the analysis latency); frames past
// that repeat the music by whole beats (one beat period back, or as many as needed),
// so the networks see the groove they would hear. Beats: the committed ones, then the
// predicted ones. A window is cut short, and the next one starts from LEAD ahead, when
// the music starts or stops or the tempo changes by more than 4%. In silence the
// windows get the silence features and a slow 50 BPM pulse: an idle sway.
import type { LiveBeatState } from '../audio/live-beats.ts';
import { FEATURE_DIM } from '../audio/constants.ts';

export const LIVE_FPS = 10;
const RING_FRAMES = 200; // 20 s of 10 fps rows: more than a window plus the analysis latency
const TEMPO_CUT = 0.04;
/** The idle sway's pulse, frames (1.2 s: 50 BPM). */
export const IDLE_PULSE_FRAMES = 12;

export interface WindowShape {
  readonly windowFrames: number;
  readonly seedFrames: number;
}

export interface LiveWindowPlan {
  readonly firstNewFrame: number;
  /** Frame of the window's first row (its seed first, except in the first window). */
  readonly windowStart: number;
  readonly mode: 'idle' | 'dance';
  readonly tempoBpm: number;
  /** (T × 73) features, or null for silence. */
  readonly audio: Float32Array | null;
  readonly beats: number[];
}

export class LivePlanner {
  private readonly rows = new Float32Array(RING_FRAMES * FEATURE_DIM);
  private knownFrames = 0;
  private beats: LiveBeatState | null = null;
  private last: { start: number; end: number; firstNew: number; mode: 'idle' | 'dance'; tempoBpm: number; first: boolean } | null = null;

  constructor(private readonly shape: WindowShape) {}

  /** Final 10 fps feature rows from the analysis (consecutive from `firstFrame`). */
  addRows(firstFrame: number, motion: Float32Array): void {
    const n = motion.length / FEATURE_DIM;
    for (let i = 0; i < n; i++) this.rows.set(motion.subarray(i * FEATURE_DIM, (i + 1) * FEATURE_DIM), ((firstFrame + i) % RING_FRAMES) * FEATURE_DIM);
    this.knownFrames = Math.max(this.knownFrames, firstFrame + n);
  }

  setBeats(state: LiveBeatState): void {
    this.beats = state;
  }

  /** The next window to generate at live time `nowSeconds`, or null when none is due yet. */
  plan(nowSeconds: number, leadSeconds: number): LiveWindowPlan | null {
    const { windowFrames: T, seedFrames: TS } = this.shape;
    const state = this.beats;
    const mode: 'idle' | 'dance' = state?.mode === 'dancing' ? 'dance' : 'idle';
    const tempoBpm = mode === 'dance' && state ? state.tempoBpm : 0;
    const ahead = Math.ceil((nowSeconds + leadSeconds) * LIVE_FPS);
    const last = this.last;
    let firstNew: number;
    if (!last) firstNew = ahead;
    else {
      const changed = mode !== last.mode || (mode === 'dance' && Math.abs(tempoBpm / last.tempoBpm - 1) > TEMPO_CUT);
      // The music starting while the first (idle) window plays may cut it after its first
      // frame (the session seeds the next window with the seed bank's poses and the frames
      // so far); any other cut comes after the window's own 2 s of seed.
      const early = last.first && last.mode === 'idle';
      if (changed) firstNew = Math.max(ahead, early ? last.firstNew + 1 : last.start + TS);
      else if (ahead >= last.end) firstNew = last.end > nowSeconds * LIVE_FPS ? last.end : ahead;
      else return null;
      // A cut before this window's own new frames would leave it no seed of its own.
      if (firstNew < last.firstNew) firstNew = last.firstNew;
    }
    const windowStart = last ? firstNew - TS : firstNew;
    const audio = mode === 'dance' ? this.windowAudio(windowStart, T, tempoBpm) : null;
    const beats = mode === 'dance' && state ? danceBeats(state, windowStart, T) : idleBeats(windowStart, T);
    this.last = { start: windowStart, end: windowStart + T, firstNew, mode, tempoBpm, first: !last };
    return { firstNewFrame: firstNew, windowStart, mode, tempoBpm, audio, beats };
  }

  private windowAudio(start: number, T: number, tempoBpm: number): Float32Array {
    const out = new Float32Array(T * FEATURE_DIM);
    const period = (60 / tempoBpm) * LIVE_FPS;
    const oldest = Math.max(0, this.knownFrames - RING_FRAMES);
    for (let t = 0; t < T; t++) {
      let f = start + t;
      // Past the analysed audio: whole beats back until the frame has been heard.
      for (let n = 1; f >= this.knownFrames && n < 1000; n++) f = start + t - Math.round(n * period);
      f = Math.min(Math.max(f, oldest), this.knownFrames - 1);
      if (f < 0) continue; // nothing heard yet: zeros (the first window waits for music anyway)
      out.set(this.rows.subarray((f % RING_FRAMES) * FEATURE_DIM, (f % RING_FRAMES + 1) * FEATURE_DIM), t * FEATURE_DIM);
    }
    return out;
  }
}

/** Beat frames inside [start, start + T): committed then predicted, deduplicated. */
export function danceBeats(state: LiveBeatState, start: number, T: number): number[] {
  const frames = new Set<number>();
  for (const t of [...state.recentBeatsSeconds, ...state.nextBeatsSeconds]) {
    const f = Math.round(t * LIVE_FPS) - start;
    if (f >= 0 && f < T) frames.add(f);
  }
  return [...frames].sort((a, b) => a - b);
}

/** The idle sway's pulse: every IDLE_PULSE_FRAMES on the absolute grid. */
export function idleBeats(start: number, T: number): number[] {
  const beats: number[] = [];
  const first = Math.ceil(start / IDLE_PULSE_FRAMES) * IDLE_PULSE_FRAMES;
  for (let f = first; f < start + T; f += IDLE_PULSE_FRAMES) beats.push(f - start);
  return beats;
}
