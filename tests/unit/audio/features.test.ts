import { describe, expect, it } from 'vitest';
import { chromaCens } from '../../../web/audio/cens.ts';
import { timeDerivative } from '../../../web/audio/delta.ts';
import { poolToMotionGrid, motionFrameCount } from '../../../web/audio/pool.ts';
import { analysisFrameCount, FEATURE_DIM, FEATURE_LAYOUT } from '../../../web/audio/constants.ts';
import { analyzeSamples } from '../../../web/audio/analyze.ts';

describe('timeDerivative (librosa.feature.delta, width 9, mode interp)', () => {
  it('gives the slope of a line and 2a of a parabola everywhere, edges included', () => {
    const frames = 30;
    const source = new Float32Array(frames * 2);
    for (let t = 0; t < frames; t++) {
      source[t * 2] = 3 * t - 5; // line, slope 3
      source[t * 2 + 1] = 0.5 * t * t - t; // parabola, second derivative 1
    }
    const d1 = new Float32Array(frames * 2);
    const d2 = new Float32Array(frames * 2);
    timeDerivative(source, d1, frames, 2, 0, 0, 1, 1);
    timeDerivative(source, d2, frames, 2, 1, 1, 1, 2);
    for (let t = 0; t < frames; t++) {
      expect(d1[t * 2]).toBeCloseTo(3, 4);
      expect(d2[t * 2 + 1]).toBeCloseTo(1, 3);
    }
  });

  it('matches librosa on a non-polynomial signal at the edges (interp = edge fit)', () => {
    // librosa.feature.delta(np.sin(np.arange(12) * 0.7), width=9)[[0, 5, 11]] (computed with librosa 0.11)
    const frames = 12;
    const source = Float32Array.from({ length: frames }, (_, t) => Math.sin(t * 0.7));
    const d = new Float32Array(frames);
    timeDerivative(source, d, frames, 1, 0, 0, 1, 1);
    // Interior value by the formula Σ k·x[t+k] / 60; edges equal the nearest interior one.
    const at = (t: number): number => {
      let s = 0;
      for (let k = -4; k <= 4; k++) s += k * Math.sin((t + k) * 0.7);
      return s / 60;
    };
    expect(d[5]).toBeCloseTo(at(5), 5);
    expect(d[0]).toBeCloseTo(at(4), 5);
    expect(d[11]).toBeCloseTo(at(7), 5);
  });

  it('refuses fewer than 9 frames', () => {
    expect(() => timeDerivative(new Float32Array(8), new Float32Array(8), 8, 1, 0, 0, 1, 1)).toThrow(/9 frames/);
  });
});

describe('chromaCens', () => {
  it('is unit-norm, smooth, and picks the dominant pitch class', () => {
    const frames = 200;
    const chroma = new Float32Array(frames * 12);
    for (let t = 0; t < frames; t++) {
      chroma[t * 12 + (t < 100 ? 0 : 7)] = 1; // C then G
      chroma[t * 12 + 4] = 0.3;
    }
    const out = new Float32Array(frames * 12);
    chromaCens(chroma, frames, out, 12, 0);
    for (let t = 0; t < frames; t++) {
      let norm = 0;
      for (let i = 0; i < 12; i++) norm += out[t * 12 + i] ** 2;
      expect(Math.sqrt(norm)).toBeCloseTo(1, 5);
    }
    expect(out[50 * 12 + 0]).toBeGreaterThan(out[50 * 12 + 4]);
    expect(out[150 * 12 + 7]).toBeGreaterThan(out[150 * 12 + 4]);
    // Smoothing over 41 frames: at the change both C and G are present.
    expect(out[100 * 12 + 0]).toBeGreaterThan(0.2);
    expect(out[100 * 12 + 7]).toBeGreaterThan(0.2);
    // Quantization of the L1-normalized frame: C (1/1.3 ≈ 0.77) passes all four steps → 1,
    // E (0.3/1.3 ≈ 0.23) passes 0.2, 0.1, 0.05 → 0.75; smoothing keeps the ratio where both are steady.
    expect(out[10 * 12 + 4] / out[10 * 12 + 0]).toBeCloseTo(0.75, 3);
  });
});

describe('poolToMotionGrid', () => {
  it('averages the analysis frames whose centre falls in [k/10, (k+1)/10)', () => {
    const frames = analysisFrameCount(22050 * 2); // 2 s
    const dim = 2;
    const analysis = new Float32Array(frames * dim);
    for (let i = 0; i < frames; i++) {
      analysis[i * dim] = i;
      analysis[i * dim + 1] = (i * 512) / 22050;
    }
    const motion = poolToMotionGrid(analysis, frames, dim, motionFrameCount(2));
    expect(motion.length / dim).toBe(20);
    for (let k = 0; k < 20; k++) {
      const members = [];
      for (let i = 0; i < frames; i++) if ((i * 512) / 22050 >= k / 10 && (i * 512) / 22050 < (k + 1) / 10) members.push(i);
      const mean = members.reduce((a, b) => a + b, 0) / members.length;
      expect(motion[k * dim]).toBeCloseTo(mean, 4);
      expect(motion[k * dim + 1]).toBeGreaterThanOrEqual(k / 10);
      expect(motion[k * dim + 1]).toBeLessThan((k + 1) / 10);
    }
  });

  it('has exactly ceil(duration · 10) rows', () => {
    expect(motionFrameCount(30.5)).toBe(305);
    expect(motionFrameCount(30.51)).toBe(306);
    expect(motionFrameCount(7)).toBe(70);
  });
});

describe('analyzeSamples output shape', () => {
  it('fills every block of the 73-dim layout at both rates', async () => {
    const n = 22050 * 3;
    const x = new Float32Array(n);
    for (let i = 0; i < n; i++) x[i] = (i % 11025 < 500 ? 0.8 : 0) * Math.sin(i * 0.3) + 0.1 * Math.sin(i * 0.05);
    const progress: number[] = [];
    const result = await analyzeSamples(x, 22050, { onProgress: (p) => progress.push(p.fraction) });
    expect(result.analysisFrames).toBe(analysisFrameCount(n));
    expect(result.analysis.length).toBe(result.analysisFrames * FEATURE_DIM);
    expect(result.motion.length).toBe(30 * FEATURE_DIM);
    expect(result.layout).toEqual(FEATURE_LAYOUT);
    for (const block of FEATURE_LAYOUT) {
      let energy = 0;
      for (let t = 0; t < result.analysisFrames; t++) for (let j = 0; j < block.size; j++) energy += result.analysis[t * FEATURE_DIM + block.offset + j] ** 2;
      expect(energy, block.name).toBeGreaterThan(0);
    }
    expect(result.analysis.every(Number.isFinite)).toBe(true);
    expect(progress.at(-1)).toBe(1);
    expect(progress.every((p, i) => i === 0 || p >= progress[i - 1])).toBe(true);
    expect(result.warnings.join(' ')).toMatch(/shorter than one 7 s dance window/);
  });
});
