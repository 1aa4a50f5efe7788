import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { execFileSync } from 'node:child_process';
import { readFileSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { GenerationEngine, type WindowResult } from '../../../web/generation/engine.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { JOIN_EASE_FRAMES } from '../../../web/motion/grounding.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { makeTinyModels, python, syntheticSong, writeFeatureFolder } from './fixtures.ts';

let modelDir: string;
let engine: GenerationEngine;

beforeAll(async () => {
  modelDir = makeTinyModels();
  engine = await GenerationEngine.create(await loadModelSet(folderModelSource(modelDir)));
}, 120_000);
afterAll(async () => {
  await engine?.dispose();
});

function maxAbsDiff(a: Float32Array, b: Float32Array): number {
  expect(a.length).toBe(b.length);
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i] - b[i]));
  return m;
}

describe('GenerationEngine (tiny models, Node WASM)', () => {
  test('reports WASM with the reason WebGPU was skipped', () => {
    expect(engine.backend.backend).toBe('wasm');
    expect(engine.backend.fallbacks).toHaveLength(1);
    expect(engine.backend.fallbacks[0].backend).toBe('webgpu');
    expect(engine.backend.fallbacks[0].reason).toMatch(/WebGPU/);
  });

  test('the same song and seed give the same dance; another seed another dance', async () => {
    const song = syntheticSong(260);
    const a = await engine.generate(song, { seed: 5 });
    const b = await engine.generate(song, { seed: 5 });
    const c = await engine.generate(song, { seed: 6, seedIndex: 5 % 3 });
    expect(maxAbsDiff(a.positions, b.positions)).toBe(0);
    expect(maxAbsDiff(a.positions, c.positions)).toBeGreaterThan(1e-3);
    expect(a.complete).toBe(true);
    expect(a.frameCount).toBe(260);
  });

  test('streams windows in order, tiling the song exactly, into one buffer', async () => {
    const song = syntheticSong(333);
    const motion = engine.createMotion(song);
    const seen: WindowResult[] = [];
    for await (const w of engine.windows(song, motion, { seed: 1 })) {
      expect(motion.frameCount).toBe(w.startFrame + w.frameCount);
      expect(w.positions.buffer).toBe(motion.positions.buffer);
      seen.push(w);
    }
    // Window k covers [50k, 50k + 70): 0..69, then 50 new frames each, the last trimmed.
    expect(seen.map((w) => [w.startFrame, w.frameCount])).toEqual([[0, 70], [70, 50], [120, 50], [170, 50], [220, 50], [270, 50], [320, 13]]);
    expect(seen.every((w) => w.windowCount === 7)).toBe(true);
  });

  test('bones keep their lengths, the root path has no jumps at window joins, the feet are on the floor', async () => {
    const song = syntheticSong(400);
    const motion = await engine.generate(song, { seed: 2 });
    const { parents, boneChildren, boneLengthsMetres } = motion.skeleton;
    const J = parents.length;
    const p = motion.positions;
    for (let f = 0; f < motion.frameCount; f += 37) {
      boneChildren.forEach((c, b) => {
        const q = parents[c];
        const d = Math.hypot(p[(f * J + c) * 3] - p[(f * J + q) * 3], p[(f * J + c) * 3 + 1] - p[(f * J + q) * 3 + 1], p[(f * J + c) * 3 + 2] - p[(f * J + q) * 3 + 2]);
        expect(d).toBeCloseTo(boneLengthsMetres[b], 5);
      });
    }
    // The tiny trajectory moves the root by at most 0.01·|mean bone| ≤ 0.01√3 per frame,
    // and holding a planted foot (contact: slower than 0.3 m/s) adds at most 0.03 m.
    const root = 2;
    const feet = ['left_heel', 'left_toe', 'right_heel', 'right_toe'].map((n) => motion.skeleton.jointNames.indexOf(n));
    for (let f = 0; f < motion.frameCount; f++) {
      // Height from the feet: every frame's lowest foot point is on the floor, y = 0, but
      // for the first few frames after a join (window k ≥ 1 starts at 50k + 20), eased in.
      const easing = f >= 70 && (f - 70) % 50 < JOIN_EASE_FRAMES;
      if (!easing) expect(Math.min(...feet.map((j) => p[(f * J + j) * 3 + 1]))).toBeCloseTo(0, 6);
      if (f === 0) continue;
      const step = Math.hypot(p[(f * J + root) * 3] - p[((f - 1) * J + root) * 3], p[(f * J + root) * 3 + 2] - p[((f - 1) * J + root) * 3 + 2]);
      expect(step).toBeLessThan(0.0175 + 0.03);
    }
    // Window 0 starts at x = z = 0.
    expect(p[root * 3]).toBe(0);
    expect(p[root * 3 + 2]).toBe(0);
  });

  test('a song under 7 s is one padded window trimmed to the song', async () => {
    const song = syntheticSong(31);
    const motion = engine.createMotion(song);
    const windows: WindowResult[] = [];
    for await (const w of engine.windows(song, motion)) windows.push(w);
    expect(windows).toHaveLength(1);
    expect(windows[0].frameCount).toBe(31);
    expect(motion.positions.length).toBe(31 * 23 * 3);
    expect(motion.positions.every(Number.isFinite)).toBe(true);
  });

  test('silence (no beats, zero features) still gives a moving dance', async () => {
    const frames = 150;
    const song = { durationSeconds: 15, beatTimesSeconds: [], motion: new Float32Array(frames * 73) };
    const motion = await engine.generate(song, { seed: 3 });
    expect(motion.positions.every(Number.isFinite)).toBe(true);
    const J3 = 23 * 3;
    let moved = 0;
    for (let f = 1; f < frames; f++) {
      let d = 0;
      for (let i = 0; i < J3; i++) d = Math.max(d, Math.abs(motion.positions[f * J3 + i] - motion.positions[(f - 1) * J3 + i]));
      if (d > 1e-4) moved++;
    }
    expect(moved).toBeGreaterThan(frames * 0.5);
  });

  test('over 30 minutes: memory stays bounded by the output buffer', async () => {
    const frames = 31 * 60 * 10;
    const song = syntheticSong(frames);
    const motion = engine.createMotion(song);
    let heapAt50 = 0;
    let last: WindowResult | undefined;
    for await (const w of engine.windows(song, motion, { seed: 9 })) {
      if (w.index === 50) heapAt50 = process.memoryUsage().heapUsed;
      last = w;
    }
    const heapGrowth = process.memoryUsage().heapUsed - heapAt50;
    expect(last?.windowCount).toBe(Math.ceil((frames - 70) / 50) + 1);
    expect(motion.frameCount).toBe(frames);
    expect(motion.positions.length).toBe(frames * 23 * 3);
    // 320 more windows must not keep per-window tensors (each ~50 KB): far below 16 MB.
    expect(heapGrowth).toBeLessThan(16 * 1024 * 1024);
  }, 120_000);

  test('bad options get clear errors', async () => {
    const song = syntheticSong(80);
    await expect(engine.generate(song, { seedIndex: 7 })).rejects.toThrow(/seedIndex 7 is out of range: the seed bank has 3 seeds/);
    await expect(engine.generate({ ...song, motion: new Float32Array(100) })).rejects.toThrow(/not a multiple of 73/);
    await expect(engine.generate(song, { silenceFeatures: new Float32Array(5) })).rejects.toThrow(/silenceFeatures must have 73/);
  });

  test('matches the Python reference (onnxruntime) within 1e-3', async () => {
    const song = syntheticSong(275, 190); // 22 beats per window: exercises beat thinning too
    const silence = new Float32Array(73).fill(-0.5);
    const motion = await engine.generate(song, { seed: 11, silenceFeatures: silence });
    const features = writeFeatureFolder(song);
    const out = path.join(mkdtempSync(path.join(tmpdir(), 'dance-ref-')), 'positions.f32');
    const silencePath = path.join(path.dirname(out), 'silence.f32');
    (await import('node:fs')).writeFileSync(silencePath, Buffer.from(silence.buffer));
    const report = JSON.parse(
      execFileSync(python, [path.join(repoRoot, 'bench/reference_generate.py'), '--models', modelDir, '--features', features, '--out', out, '--seed', '11', '--silence', silencePath]).toString(),
    ) as { frames: number; windows: number };
    expect(report).toMatchObject({ frames: 275, windows: 6 });
    const buf = readFileSync(out);
    const reference = new Float32Array(buf.buffer, buf.byteOffset, buf.byteLength / 4);
    expect(maxAbsDiff(motion.positions, reference)).toBeLessThan(1e-3);
  });
});
