// The shipped networks with spec.json's footShape switched on (export --foot-shape): the
// Node engine keeps every foot in the capture's shape, the rest of the dance is the same
// networks' (the first window's upper body is identical), and the Python reference
// engine (bench/reference_generate.py, the evaluation's twin) gives the same dance.
import { mkdtempSync, readFileSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import type { DanceMotion } from '../../../web/motion/types.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { maxAbsDifference, referencePositions, syntheticSong } from './fixtures.ts';

const shipped = path.join(repoRoot, 'public/models');
const SHAPE = { footAngleDeg: [104, 150], minShinSoleDeg: 43 };
const song = syntheticSong(190, 128);
let folder = '';
let plain: GenerationEngine;
let shaped: GenerationEngine;

beforeAll(async () => {
  folder = mkdtempSync(path.join(tmpdir(), 'dance-foot-shape-'));
  for (const file of ['bps.onnx', 'rps.onnx', 'traj.onnx', 'seeds.json']) symlinkSync(path.join(shipped, file), path.join(folder, file));
  const spec = JSON.parse(readFileSync(path.join(shipped, 'spec.json'), 'utf8')) as Record<string, unknown>;
  delete spec.footShape;
  delete spec.tempoWarp; // the feet alone (the warp's read-back interpolates between shaped frames)
  writeFileSync(path.join(folder, 'spec.json'), JSON.stringify({ ...spec, footShape: SHAPE }));
  const plainFolder = mkdtempSync(path.join(tmpdir(), 'dance-plain-feet-'));
  for (const file of ['bps.onnx', 'rps.onnx', 'traj.onnx', 'seeds.json']) symlinkSync(path.join(shipped, file), path.join(plainFolder, file));
  writeFileSync(path.join(plainFolder, 'spec.json'), JSON.stringify(spec));
  [plain, shaped] = await Promise.all([
    loadModelSet(folderModelSource(plainFolder)).then((m) => GenerationEngine.create(m)),
    loadModelSet(folderModelSource(folder)).then((m) => GenerationEngine.create(m)),
  ]);
}, 120_000);
afterAll(async () => {
  await Promise.all([plain?.dispose(), shaped?.dispose()]);
});

type V = [number, number, number];
function joint(m: DanceMotion, f: number, name: string): V {
  const J = m.skeleton.jointNames.length;
  const o = (f * J + m.skeleton.jointNames.indexOf(name)) * 3;
  return [m.positions[o], m.positions[o + 1], m.positions[o + 2]];
}
function deg(a: V, b: V, c: V): number {
  // The angle between the bones a→b and b→c.
  const u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  const v = [c[0] - b[0], c[1] - b[1], c[2] - b[2]];
  const cos = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (Math.hypot(...u) * Math.hypot(...v));
  return (Math.acos(Math.max(-1, Math.min(1, cos))) * 180) / Math.PI;
}
/** Share of frames × feet whose foot angle is outside the range (0.01° slack for float32). */
function outOfShape(m: DanceMotion): number {
  let out = 0;
  for (let f = 0; f < m.frameCount; f++) {
    for (const side of ['left', 'right']) {
      const a = deg(joint(m, f, `${side}_ankle`), joint(m, f, `${side}_heel`), joint(m, f, `${side}_toe`));
      if (a < SHAPE.footAngleDeg[0] - 0.01 || a > SHAPE.footAngleDeg[1] + 0.01) out++;
    }
  }
  return out / (2 * m.frameCount);
}

describe('foot shape in the engine (spec.json footShape)', () => {
  test('every foot is in the capture\'s shape; without the field the networks\' feet are not', async () => {
    const [a, b] = await Promise.all([plain.generate(song, { seed: 4 }), shaped.generate(song, { seed: 4 })]);
    const before = outOfShape(a);
    console.log(`feet out of the capture's shape: ${(100 * before).toFixed(1)} % of frames as predicted, ${(100 * outOfShape(b)).toFixed(1)} % shaped`);
    expect(before).toBeGreaterThan(0.05);
    expect(outOfShape(b)).toBe(0);
    // Shaping touches only the feet's bones: in frame 0 (no join, no trajectory yet) the
    // hands stand where they stood relative to the waist.
    for (const name of ['left_hand', 'right_hand', 'head_a']) {
      const rel = (m: DanceMotion): V => joint(m, 0, name).map((x, i) => x - joint(m, 0, 'spine')[i]) as V;
      for (let i = 0; i < 3; i++) expect(rel(b)[i]).toBeCloseTo(rel(a)[i], 5);
    }
  });

  test('the Python reference engine gives the same shaped dance within 1e-3', async () => {
    const motion = await shaped.generate(song, { seed: 4 });
    const reference = referencePositions(folder, song, 4);
    expect(reference.length).toBe(motion.positions.length);
    const worst = maxAbsDifference(reference, motion.positions);
    console.log(`shaped engine vs Python reference, max |Δ| = ${worst.toExponential(2)} m`);
    expect(worst).toBeLessThan(1e-3);
  });
});
