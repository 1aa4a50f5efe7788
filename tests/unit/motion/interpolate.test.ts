import { describe, expect, test } from 'vitest';
import { MotionSampler, jointOrder } from '../../../web/motion/interpolate.ts';
import type { DanceMotion } from '../../../web/motion/types.ts';
import { proceduralDance } from '../../helpers/dance-motion.ts';

const motion = proceduralDance({ frames: 40, tempoBpm: 128, travelMetresPerSecond: [0.3, -0.1] });
const joints = motion.skeleton.jointNames.length;

function at(sampler: MotionSampler, m: DanceMotion, t: number): Float32Array {
  const out = new Float32Array(joints * 3);
  expect(sampler.sample(m, t, out)).toBe(true);
  return out;
}

function maxAbsDiff(a: Float32Array, b: Float32Array): number {
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
  return worst;
}

describe('MotionSampler', () => {
  const sampler = new MotionSampler(motion.skeleton);

  test('reproduces every frame exactly at its time', () => {
    for (let k = 0; k < motion.frameCount; k++) {
      const frame = motion.positions.subarray(k * joints * 3, (k + 1) * joints * 3);
      expect(maxAbsDiff(at(sampler, motion, k / motion.fps), frame)).toBeLessThan(1e-5);
    }
  });

  test('has no step and no velocity jump at frame boundaries, unlike linear interpolation', () => {
    const eps = 1e-4;
    let worstStep = 0;
    let worstKink = 0;
    let linearKink = 0;
    let fastest = 0;
    for (let k = 2; k < motion.frameCount - 2; k++) {
      const t = k / motion.fps;
      const [a, b, c, d] = [t - 2 * eps, t - eps, t + eps, t + 2 * eps].map((s) => at(sampler, motion, s));
      worstStep = Math.max(worstStep, maxAbsDiff(b, c));
      const vLeft = b.map((v, i) => (v - a[i]) / eps);
      const vRight = d.map((v, i) => (v - c[i]) / eps);
      worstKink = Math.max(worstKink, maxAbsDiff(vLeft, vRight));
      // Linear interpolation's velocity jump, the stepping the sampler must avoid.
      const stride = joints * 3;
      const prev = motion.positions.subarray((k - 1) * stride, k * stride);
      const cur = motion.positions.subarray(k * stride, (k + 1) * stride);
      const next = motion.positions.subarray((k + 1) * stride, (k + 2) * stride);
      const linLeft = cur.map((v, i) => (v - prev[i]) * motion.fps);
      const linRight = next.map((v, i) => (v - cur[i]) * motion.fps);
      linearKink = Math.max(linearKink, maxAbsDiff(linLeft, linRight));
      fastest = Math.max(fastest, maxAbsDiff(linLeft, new Float32Array(stride)));
    }
    // Across a 0.2 ms window a position may change by speed × 0.2 ms, not more.
    expect(worstStep).toBeLessThan(fastest * 2 * eps * 1.5);
    expect(linearKink).toBeGreaterThan(0.5);
    expect(worstKink).toBeLessThan(linearKink * 0.05);
  });

  test('keeps bone lengths between frames', () => {
    const { parents, jointNames } = motion.skeleton;
    for (const t of [0.05, 0.37, 1.234, 2.99]) {
      const pose = at(sampler, motion, t);
      const k = Math.floor(t * motion.fps);
      for (let j = 0; j < jointNames.length; j++) {
        const p = parents[j];
        if (p < 0) continue;
        const len = (o: Float32Array, base: number) =>
          Math.hypot(o[base + j * 3] - o[base + p * 3], o[base + j * 3 + 1] - o[base + p * 3 + 1], o[base + j * 3 + 2] - o[base + p * 3 + 2]);
        expect(len(pose, 0)).toBeCloseTo(len(motion.positions, k * joints * 3), 5);
      }
    }
  });

  test('holds the ends and handles a motion still streaming', () => {
    const streaming: DanceMotion = { ...motion, frameCount: 0, complete: false };
    const out = new Float32Array(joints * 3).fill(7);
    expect(sampler.sample(streaming, 1, out)).toBe(false);
    expect(out[0]).toBe(7);
    streaming.frameCount = 3;
    const last = motion.positions.subarray(2 * joints * 3, 3 * joints * 3);
    expect(maxAbsDiff(at(sampler, streaming, 5), last)).toBeLessThan(1e-6);
    expect(maxAbsDiff(at(sampler, streaming, -1), motion.positions.subarray(0, joints * 3))).toBeLessThan(1e-6);
  });

  test('rejects parents that are not a tree', () => {
    expect(() => jointOrder([1, 0])).toThrow(/tree/);
  });
});
