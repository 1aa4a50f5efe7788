// Live mode's window planner: when windows are asked for, that each is seeded by the
// end of the previous one (or by the 2 s before a cut), the features (heard rows, then
// the music repeated by whole beats) and the beats it carries.
import { describe, expect, it } from 'vitest';
import { FEATURE_DIM } from '../../../web/audio/constants.ts';
import type { LiveBeatState } from '../../../web/audio/live-beats.ts';
import { IDLE_PULSE_FRAMES, LivePlanner } from '../../../web/ui/live-planner.ts';

const shape = { windowFrames: 70, seedFrames: 20 };

function dancing(tempoBpm: number, nowSeconds: number): LiveBeatState {
  const period = 60 / tempoBpm;
  const beats = Array.from({ length: 40 }, (_, k) => 0.25 + k * period);
  return {
    mode: 'dancing', nowSeconds, tempoBpm, musicStartSeconds: 0,
    recentBeatsSeconds: beats.filter((t) => t <= nowSeconds && t > nowSeconds - 8),
    nextBeatsSeconds: beats.filter((t) => t > nowSeconds),
  };
}

/** Rows whose every value is the frame's index: shows which heard frame fed which window row. */
function rows(first: number, count: number): Float32Array {
  const out = new Float32Array(count * FEATURE_DIM);
  for (let i = 0; i < count; i++) out.fill(first + i, i * FEATURE_DIM, (i + 1) * FEATURE_DIM);
  return out;
}

describe('LivePlanner', () => {
  it('idles with the silence features and a 50 BPM pulse, each window seeded by the end of the previous one', () => {
    const planner = new LivePlanner(shape);
    const first = planner.plan(0.3, 0.8)!;
    expect(first).toMatchObject({ mode: 'idle', firstNewFrame: 11, windowStart: 11, audio: null });
    expect(first.beats.every((f) => (f + first.windowStart) % IDLE_PULSE_FRAMES === 0)).toBe(true);
    expect(first.beats.length).toBe(6);
    expect(planner.plan(1, 0.8)).toBeNull(); // the first window still covers what is ahead
    const second = planner.plan(7.3, 0.8)!; // 7.3 + 0.8 s reaches the first window's end (frame 81)
    expect(second).toMatchObject({ mode: 'idle', firstNewFrame: 81, windowStart: 61 });
  });

  it('cuts at once when the music starts, and feeds heard rows then the music one beat back', () => {
    const planner = new LivePlanner(shape);
    planner.plan(0, 0.8);
    planner.addRows(0, rows(0, 30)); // 3 s heard
    planner.setBeats(dancing(120, 3.5));
    const plan = planner.plan(3.5, 0.8)!;
    expect(plan.mode).toBe('dance');
    expect(plan.firstNewFrame).toBe(43); // ceil((3.5 + 0.8) · 10)
    expect(plan.windowStart).toBe(23); // seeded by the 2 s before the cut
    const rowAt = (t: number): number => plan.audio![t * FEATURE_DIM];
    for (let t = 0; t < 7; t++) expect(rowAt(t)).toBe(23 + t); // heard frames 23..29
    // Frame 30 onwards is not heard yet: 120 BPM = 5 frames a beat, so whole beats back.
    for (let t = 7; t < 70; t++) {
      const f = 23 + t;
      expect(rowAt(t)).toBeLessThan(30);
      expect((f - rowAt(t)) % 5).toBe(0);
    }
    // Beats: 0.25 + k · 0.5 s → frames 3, 8, 13, …; those inside [23, 93).
    expect(plan.beats).toEqual([0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65]);
  });

  it('music just after Listen: the dance cuts into the first window at LEAD ahead, not after its 2 s', () => {
    const planner = new LivePlanner(shape);
    expect(planner.plan(0.3, 0.8)).toMatchObject({ mode: 'idle', firstNewFrame: 11, windowStart: 11 });
    planner.addRows(0, rows(0, 12));
    planner.setBeats(dancing(120, 1.2));
    const plan = planner.plan(1.2, 0.5)!;
    expect(plan).toMatchObject({ mode: 'dance', firstNewFrame: 17, windowStart: -3 });
    // Never at the first window's own first frame: the session needs a frame shown before the cut.
    const early = new LivePlanner(shape);
    early.plan(0.3, 0.8);
    early.setBeats(dancing(120, 0.35));
    expect(early.plan(0.35, 0.2)!.firstNewFrame).toBe(12);
  });

  it('cuts when the tempo changes by more than 4%, not for a smaller drift', () => {
    const planner = new LivePlanner(shape);
    planner.addRows(0, rows(0, 40));
    planner.setBeats(dancing(120, 4));
    expect(planner.plan(4, 0.8)!.firstNewFrame).toBe(48);
    planner.setBeats(dancing(122, 4.5));
    expect(planner.plan(4.5, 0.8)).toBeNull();
    planner.setBeats(dancing(132, 5));
    const cut = planner.plan(5, 0.8)!;
    expect(cut).toMatchObject({ firstNewFrame: 68, windowStart: 48, tempoBpm: 132 });
  });
});
