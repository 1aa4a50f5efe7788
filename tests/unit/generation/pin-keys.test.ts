// Pinning an edited beat's pose into RPS's output (window.ts pinKeyPoses): the beat shows
// the chosen pose exactly, the key frames either side keep RPS's poses, nothing outside
// their span (or outside the frames the window may change) moves, and a jump RPS makes
// into the pinned beat is spread over the frames before it.
import { describe, expect, test } from 'vitest';
import { PIN_REACH_FRAMES, pinKeyPoses } from '../../../web/generation/window.ts';

const BONES = 4;
const P = BONES * 3;
const T = 70;

/** Smoothly turning unit bone vectors, T × BONES × 3. */
function smoothPoses(phase = 0): Float32Array {
  const out = new Float32Array(T * P);
  for (let t = 0; t < T; t++) {
    for (let b = 0; b < BONES; b++) {
      const a = 0.05 * t + b + phase;
      const v = [Math.cos(a), Math.sin(a) * 0.6, 0.5 + 0.2 * Math.sin(0.3 * a + b)];
      const n = Math.hypot(...v);
      v.forEach((x, i) => (out[t * P + b * 3 + i] = x / n));
    }
  }
  return out;
}

const frameOf = (poses: Float32Array, t: number): Float32Array => poses.slice(t * P, (t + 1) * P);
const angle = (a: Float32Array, b: Float32Array): number => {
  let sum = 0;
  for (let i = 0; i < a.length; i += 3) sum += Math.acos(Math.min(1, a[i] * b[i] + a[i + 1] * b[i + 1] + a[i + 2] * b[i + 2]));
  return sum / (a.length / 3);
};
const changed = (a: Float32Array, b: Float32Array): number[] =>
  Array.from({ length: T }, (_, t) => t).filter((t) => frameOf(a, t).some((v, i) => v !== b[t * P + i]));

describe('pinKeyPoses', () => {
  const keys = [5, 10, 15, 20, 26, 31];
  // Key poses far from RPS's: another phase of the same motion, one per key frame.
  const other = smoothPoses(2);
  const keyPoses = new Float32Array(keys.length * P);
  keys.forEach((f, i) => keyPoses.set(frameOf(other, f), i * P));

  test('the pinned beat takes its key pose; only the frames between its neighbouring keys move, toward it', () => {
    const rps = smoothPoses();
    const poses = rps.slice();
    pinKeyPoses(poses, keys, keyPoses, [20], BONES, 20, T);
    expect(angle(frameOf(poses, 20), frameOf(other, 20))).toBeLessThan(1e-3);
    // Frames 16 … 19 are before `from` (the seed): untouched; 21 … 25 move; 26 (the next key) does not.
    expect(changed(poses, rps)).toEqual([20, 21, 22, 23, 24, 25]);
    for (let t = 21; t < 26; t++) {
      expect(angle(frameOf(poses, t), frameOf(other, 20))).toBeLessThan(angle(frameOf(rps, t), frameOf(other, 20)));
      // Closer to the beat, closer to its pose.
      expect(angle(frameOf(poses, t), frameOf(other, 20))).toBeGreaterThan(angle(frameOf(poses, t - 1), frameOf(other, 20)) - 1e-6);
    }
    for (let i = 0; i < poses.length; i += 3) expect(Math.hypot(poses[i], poses[i + 1], poses[i + 2])).toBeCloseTo(1, 5);
  });

  test('it reaches back to the previous key where the window may change those frames, and spreads a jump into the beat', () => {
    // RPS holds the seed's last pose through frame 19 and jumps at 20.
    const rps = smoothPoses();
    for (let t = 0; t < 20; t++) rps.set(frameOf(rps, 0), t * P);
    const jumpBefore = angle(frameOf(rps, 19), frameOf(other, 20));
    const poses = rps.slice();
    pinKeyPoses(poses, keys, keyPoses, [20], BONES, 0, T);
    expect(changed(poses, rps)).toEqual([16, 17, 18, 19, 20, 21, 22, 23, 24, 25]);
    let largest = 0;
    for (let t = 16; t <= 20; t++) largest = Math.max(largest, angle(frameOf(poses, t), frameOf(poses, t - 1)));
    expect(largest).toBeLessThan(0.6 * jumpBefore);
    expect(angle(frameOf(poses, 20), frameOf(other, 20))).toBeLessThan(1e-3);
  });

  test('two pinned beats side by side both hold; pins that are not keys, or outside the frames allowed, change nothing', () => {
    const rps = smoothPoses();
    const poses = rps.slice();
    pinKeyPoses(poses, keys, keyPoses, [20, 26], BONES, 20, T);
    expect(angle(frameOf(poses, 20), frameOf(other, 20))).toBeLessThan(1e-3);
    expect(angle(frameOf(poses, 26), frameOf(other, 26))).toBeLessThan(1e-3);
    expect(changed(poses, rps)).toEqual([20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30]);
    const same = rps.slice();
    pinKeyPoses(same, keys, keyPoses, [21, 15, 31], BONES, 20, 31);
    expect(changed(same, rps)).toEqual([]);
  });

  test(`the last key reaches ${PIN_REACH_FRAMES} frames past it`, () => {
    const rps = smoothPoses();
    const poses = rps.slice();
    pinKeyPoses(poses, keys, keyPoses, [31], BONES, 20, T);
    expect(changed(poses, rps)).toEqual([27, 28, 29, 30, 31, 32, 33, 34, 35]);
  });
});
