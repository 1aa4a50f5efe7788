// The shipped model set (public/models): the Node engine against the export's fixture
// (PyTorch outputs) and against the Python reference engine on a whole song.
import { afterAll, beforeAll, expect, test } from 'vitest';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { fixtureDifferences, parseFixture } from '../../../web/generation/fixture.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { python, syntheticSong, writeFeatureFolder } from './fixtures.ts';

const modelDir = path.join(repoRoot, 'public/models');
let engine: GenerationEngine;

beforeAll(async () => {
  engine = await GenerationEngine.create(await loadModelSet(folderModelSource(modelDir)));
}, 120_000);
afterAll(async () => {
  await engine?.dispose();
});

test('each shipped network reproduces the exported fixture within 1e-3', async () => {
  const fixture = parseFixture(JSON.parse(readFileSync(path.join(modelDir, 'fixture.json'), 'utf8')));
  const diffs = await fixtureDifferences((name, feeds) => engine.runNetwork(name, feeds), fixture);
  console.log(`fixture parity (Node WASM): ${JSON.stringify(diffs)}`);
  expect(Object.keys(diffs).sort()).toEqual(['bps.beat_poses', 'rps.poses_out', 'traj.root_disp']);
  for (const d of Object.values(diffs)) expect(d).toBeLessThan(1e-3);
});

test('the whole-song engine matches the Python reference within 1e-3', async () => {
  const song = syntheticSong(190, 128);
  const motion = await engine.generate(song, { seed: 4 });
  const out = path.join(mkdtempSync(path.join(tmpdir(), 'dance-ref-')), 'positions.f32');
  execFileSync(python, [path.join(repoRoot, 'bench/reference_generate.py'), '--models', modelDir, '--features', writeFeatureFolder(song), '--out', out, '--seed', '4']);
  const buf = readFileSync(out);
  const reference = new Float32Array(buf.buffer, buf.byteOffset, buf.byteLength / 4);
  expect(reference.length).toBe(motion.positions.length);
  let worst = 0;
  for (let i = 0; i < reference.length; i++) worst = Math.max(worst, Math.abs(reference[i] - motion.positions[i]));
  console.log(`engine vs Python reference, max |Δ| = ${worst.toExponential(2)} m over ${motion.frameCount} frames`);
  expect(worst).toBeLessThan(1e-3);
});

test('silence on the shipped networks: no beats, empty BPS mask, and the dance still moves', async () => {
  const frames = 120;
  const song = { durationSeconds: 12, beatTimesSeconds: [], motion: new Float32Array(frames * 73) };
  const motion = await engine.generate(song, { seed: 2 });
  expect(motion.positions.every(Number.isFinite)).toBe(true);
  const J3 = 23 * 3;
  let moving = 0;
  for (let f = 1; f < frames; f++) {
    let step = 0;
    for (let i = 0; i < J3; i++) step = Math.max(step, Math.abs(motion.positions[f * J3 + i] - motion.positions[(f - 1) * J3 + i]));
    if (step > 1e-3) moving++;
  }
  expect(moving).toBeGreaterThan((frames - 1) / 2);
});
