import { describe, expect, test } from 'vitest';
import { MAX_SEED, randomSeed, readShareState, writeShareState } from '../../../web/ui/url-state.ts';
import { fileStem, formatClock, spokenDuration } from '../../../web/ui/format.ts';
import { computePeaks, mixToMono } from '../../../web/ui/waveform.ts';

describe('share state in the URL', () => {
  test('reads a seed and the demo song', () => {
    expect(readShareState('?seed=42&song=demo')).toEqual({ seed: 42, demoSong: true, edits: null });
    expect(readShareState('')).toEqual({ seed: null, demoSong: false, edits: null });
  });
  test('ignores malformed or out-of-range seeds', () => {
    for (const bad of ['?seed=-1', '?seed=1e3', '?seed=abc', `?seed=${MAX_SEED + 1}`, '?seed=']) {
      expect(readShareState(bad).seed).toBeNull();
    }
  });
  test('writes the state, keeping unrelated parameters, and round-trips', () => {
    const search = writeShareState('?debug=1&seed=3', { seed: 77, demoSong: true });
    expect(new URLSearchParams(search).get('debug')).toBe('1');
    expect(readShareState(search)).toEqual({ seed: 77, demoSong: true, edits: null });
    expect(writeShareState('?song=demo', { seed: 5, demoSong: false })).toBe('?seed=5');
    expect(writeShareState('?seed=5', { seed: null, demoSong: false })).toBe('');
  });
  test('random seeds stay in range and differ', () => {
    const seeds = Array.from({ length: 50 }, randomSeed);
    expect(seeds.every((s) => Number.isInteger(s) && s >= 0 && s <= MAX_SEED)).toBe(true);
    expect(new Set(seeds).size).toBeGreaterThan(45);
  });
});

describe('formatting', () => {
  test('clock and spoken durations', () => {
    expect(formatClock(75.9)).toBe('1:15');
    expect(formatClock(3725)).toBe('1:02:05');
    expect(formatClock(Number.NaN)).toBe('0:00');
    expect(spokenDuration(61)).toBe('1 minute 1 second');
    expect(spokenDuration(5)).toBe('5 seconds');
  });
  test('download names are derived safely from any file name', () => {
    expect(fileStem('My Song!.mp3')).toBe('my-song');
    expect(fileStem('<img src=x onerror=alert(1)>.wav')).toBe('img-src-x-onerror-alert-1');
    expect(fileStem('....')).toBe('dance');
  });
});

describe('waveform peaks', () => {
  test('min/max per bin of a known signal', () => {
    const samples = new Float32Array([0, 0.5, -0.25, 1, -1, 0.1, 0.2, 0.3]);
    expect(Array.from(computePeaks(samples, 2))).toEqual([-0.25, 1, -1, 0.30000001192092896]);
  });
  test('more bins than samples still covers every bin', () => {
    const peaks = computePeaks(new Float32Array([0.5, -0.5]), 4);
    expect(Array.from(peaks)).toEqual([0.5, 0.5, 0.5, 0.5, -0.5, -0.5, -0.5, -0.5]);
  });
  test('rejects a bad bin count and handles an empty song', () => {
    expect(() => computePeaks(new Float32Array(4), 0)).toThrow(/positive integer/);
    expect(Array.from(computePeaks(new Float32Array(0), 2))).toEqual([0, 0, 0, 0]);
  });
  test('mono mixdown is the channel mean', () => {
    const mono = mixToMono([new Float32Array([1, 0]), new Float32Array([0, -1])]);
    expect(Array.from(mono)).toEqual([0.5, -0.5]);
  });
});
