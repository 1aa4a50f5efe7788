import { describe, expect, test } from 'vitest';
import { beatGrid, resolveTempoMap } from '../../../scripts/songs/tempo-map.ts';

describe('tempo map', () => {
  test('a constant tempo puts beat k at start + k·60/bpm and a downbeat every bar', () => {
    const grid = beatGrid([{ startSeconds: 0.25, bpm: 90, beatsPerBar: 3 }], 10);
    const period = 60 / 90;
    expect(grid.beatTimesSeconds.length).toBe(Math.ceil((10 - 0.25) / period));
    grid.beatTimesSeconds.forEach((t, k) => expect(t).toBeCloseTo(0.25 + k * period, 12));
    expect(Array.from(grid.downbeatTimesSeconds)).toEqual(Array.from(grid.beatTimesSeconds).filter((_, k) => k % 3 === 0));
    expect(grid.beatTimesSeconds[grid.beatTimesSeconds.length - 1]).toBeLessThan(10);
  });

  test('a segment starting at a beat index changes the interval exactly there and restarts the bar', () => {
    const grid = beatGrid(
      [
        { startSeconds: 0, bpm: 120, beatsPerBar: 4 },
        { startBeat: 6, bpm: 60, beatsPerBar: 4 },
      ],
      8,
    );
    expect(Array.from(grid.beatTimesSeconds)).toEqual([0, 0.5, 1, 1.5, 2, 2.5, 3, 4, 5, 6, 7]);
    expect(Array.from(grid.downbeatTimesSeconds)).toEqual([0, 2, 3, 7]);
    expect(grid.segments[1]).toEqual({ startBeat: 6, startSeconds: 3, bpm: 60, beatsPerBar: 4 });
  });

  test('a segment starting at a time cuts the previous beat interval short', () => {
    const segments = resolveTempoMap([
      { startSeconds: 0, bpm: 60, beatsPerBar: 4 },
      { startSeconds: 2.5, bpm: 120, beatsPerBar: 4 },
    ]);
    expect(segments[1]).toEqual({ startBeat: 3, startSeconds: 2.5, bpm: 120, beatsPerBar: 4 });
    const grid = beatGrid(segments, 4);
    expect(Array.from(grid.beatTimesSeconds)).toEqual([0, 1, 2, 2.5, 3, 3.5]);
  });

  test('an hour at 132 BPM stays exact (times are multiplied, not summed)', () => {
    const grid = beatGrid([{ startSeconds: 0, bpm: 132, beatsPerBar: 4 }], 3600);
    const last = grid.beatTimesSeconds.length - 1;
    expect(grid.beatTimesSeconds[last]).toBe((last * 60) / 132);
  });

  test('bad maps are refused with a message naming the segment and the rule', () => {
    expect(() => resolveTempoMap([])).toThrow(/empty/);
    expect(() => resolveTempoMap([{ bpm: 0, beatsPerBar: 4 }])).toThrow(/segment 0: bpm/);
    expect(() => resolveTempoMap([{ bpm: 100, beatsPerBar: 2.5 }])).toThrow(/beatsPerBar/);
    expect(() =>
      resolveTempoMap([
        { bpm: 100, beatsPerBar: 4 },
        { bpm: 100, beatsPerBar: 4 },
      ]),
    ).toThrow(/segment 1: give startBeat or startSeconds/);
    expect(() =>
      resolveTempoMap([
        { bpm: 60, beatsPerBar: 4 },
        { startBeat: 2, startSeconds: 3, bpm: 100, beatsPerBar: 4 },
      ]),
    ).toThrow(/startSeconds 3 makes the first beat number 3, not the given startBeat 2/);
    expect(() =>
      resolveTempoMap([
        { startSeconds: 5, bpm: 100, beatsPerBar: 4 },
        { startSeconds: 4, bpm: 100, beatsPerBar: 4 },
      ]),
    ).toThrow(/startSeconds must be after 5/);
    expect(() => beatGrid([{ bpm: 100, beatsPerBar: 4 }], 0)).toThrow(/durationSeconds/);
  });
});
