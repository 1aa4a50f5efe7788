// The engine's foot shaping (web/motion/foot-shape.ts) on hand-made and random feet, the
// spec field that switches it on, and its Python twin (models/danceanyway/eval/foot_shape.py)
// on the same poses. The whole engine with it: tests/unit/generation/foot-shape-engine.test.ts.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { describe, expect, test } from 'vitest';
import { footBones, shapeFeet, type FootShapeSpec } from '../../../web/motion/foot-shape.ts';
import { parseGenerationSpec, SpecError } from '../../../web/generation/spec.ts';
import { Mulberry32 } from '../../../web/generation/prng.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { requirePython } from '../generation/fixtures.ts';

const specJson = JSON.parse(readFileSync(path.join(repoRoot, 'public/models/spec.json'), 'utf8')) as Record<string, unknown>;
const spec = parseGenerationSpec(specJson);
const B = spec.boneChildren.length;
const feet = footBones(spec.joints, spec.boneChildren, spec.boneLengths);
const SHAPE: FootShapeSpec = { footAngleDeg: [104, 150], minShinSoleDeg: 43 };

type V = [number, number, number];
const unit = (v: V): V => {
  const n = Math.hypot(...v);
  return [v[0] / n, v[1] / n, v[2] / n];
};
const deg = (a: V, b: V): number => (Math.acos(Math.max(-1, Math.min(1, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]))) * 180) / Math.PI;
const at = (poses: Float32Array, frame: number, bone: number): V => {
  const o = (frame * B + bone) * 3;
  return [poses[o], poses[o + 1], poses[o + 2]];
};

/** One frame, every bone straight down, with the left foot's shin, heel and toe bones given. */
function frameWith(shin: V, heel: V, toe: V): Float32Array {
  const poses = new Float32Array(B * 3);
  for (let b = 0; b < B; b++) poses[b * 3 + 1] = -1;
  const f = feet[0];
  poses.set(unit(shin), f.shin * 3);
  poses.set(unit(heel), f.heel * 3);
  poses.set(unit(toe), f.toe * 3);
  return poses;
}

/** Where the toe ends up from the ankle (metres), by the foot's two bones. */
function reach(poses: Float32Array, frame = 0): V {
  const f = feet[0];
  const u = at(poses, frame, f.heel);
  const v = at(poses, frame, f.toe);
  return [0, 1, 2].map((i) => f.heelLengthMetres * u[i] + f.toeLengthMetres * v[i]) as V;
}

describe('foot shape: feet back in the capture\'s shape', () => {
  test('a foot folded into a stick is opened to the least angle, pointing where it pointed', () => {
    // Heel and toe bones almost in line, straight down: the tiptoe stick (under a shin
    // held sideways, so the ankle's own limit is not reached).
    const poses = frameWith([1, 0, 0], [0.02, -1, -0.1], [0, -1, 0.15]);
    const before = unit(reach(poses));
    expect(deg(at(poses, 0, feet[0].heel), at(poses, 0, feet[0].toe))).toBeLessThan(20);
    expect(shapeFeet(poses, B, feet, SHAPE)).toBeGreaterThanOrEqual(1);
    const f = feet[0];
    expect(deg(at(poses, 0, f.heel), at(poses, 0, f.toe))).toBeCloseTo(104, 4);
    expect(deg(unit(reach(poses)), before)).toBeLessThan(1e-3); // the ankle→toe direction is kept
    for (const b of [f.heel, f.toe]) expect(Math.hypot(...at(poses, 0, b))).toBeCloseTo(1, 6);
  });

  test('a foot inside both ranges is left exactly as it is', () => {
    // A flat foot under a vertical shin: ankle→heel down and back, heel→toe forward.
    const poses = frameWith([0, -1, 0], [0, -0.7, -0.7], [0, -0.1, 1]);
    const before = poses.slice();
    // The right foot (every bone straight down) is a stick: only it may change.
    shapeFeet(poses, B, feet, SHAPE);
    const f = feet[0];
    for (const b of [f.shin, f.heel, f.toe]) expect(at(poses, 0, b)).toEqual(at(before, 0, b));
  });

  test('an ankle bent past the capture\'s least shin–sole angle turns the whole foot, rigidly', () => {
    // Sole nearly along the shin (a pointed foot), the foot's own angle inside the range.
    const poses = frameWith([0, -1, 0], [0, 0.3, -0.95], [0, -0.98, 0.2]);
    const f = feet[0];
    const footAngle = deg(at(poses, 0, f.heel), at(poses, 0, f.toe));
    expect(footAngle).toBeGreaterThan(104);
    expect(deg(at(poses, 0, f.shin), at(poses, 0, f.toe))).toBeLessThan(43);
    shapeFeet(poses, B, feet, SHAPE);
    expect(deg(at(poses, 0, f.shin), at(poses, 0, f.toe))).toBeCloseTo(43, 4);
    expect(deg(at(poses, 0, f.heel), at(poses, 0, f.toe))).toBeCloseTo(footAngle, 4);
  });

  test('bones exactly in line (no plane of their own) still give a foot in range', () => {
    const poses = frameWith([0, -1, 0.3], [0, -1, 0], [0, -1, 0]);
    shapeFeet(poses, B, feet, SHAPE);
    const f = feet[0];
    const a = deg(at(poses, 0, f.heel), at(poses, 0, f.toe));
    expect(a).toBeGreaterThanOrEqual(104 - 1e-3);
    expect(a).toBeLessThanOrEqual(150 + 1e-3);
    expect(deg(at(poses, 0, f.shin), at(poses, 0, f.toe))).toBeGreaterThanOrEqual(43 - 1e-3);
    expect(at(poses, 0, f.toe).every(Number.isFinite)).toBe(true);
  });

  test('spec.json\'s footShape is read, a bad range is refused by name, and without it there is none', () => {
    expect(parseGenerationSpec({ ...specJson, footShape: SHAPE }).footShape).toEqual(SHAPE);
    const bad = { ...specJson, footShape: { footAngleDeg: [150, 100], minShinSoleDeg: 40 } };
    expect(() => parseGenerationSpec(bad)).toThrow(SpecError);
    expect(() => parseGenerationSpec(bad)).toThrow(/footShape\.footAngleDeg/);
    const { footShape: _, ...paper } = specJson;
    expect(parseGenerationSpec(paper).footShape).toBeUndefined();
  });

  test('the Python twin gives the same feet on 200 random frames (within 1e-5)', () => {
    const frames = 200;
    const prng = new Mulberry32(7);
    const rand = (): number => prng.nextUniform();
    const poses = new Float32Array(frames * B * 3);
    for (let i = 0; i < poses.length; i += 3) {
      const v = unit([rand() - 0.5, rand() - 0.5, rand() - 0.5]);
      poses.set(v, i);
    }
    const shape = SHAPE;
    const specFile = path.join(mkdtempSync(path.join(tmpdir(), 'foot-shape-')), 'spec.json');
    writeFileSync(specFile, JSON.stringify({ ...specJson, footShape: SHAPE }));
    const script = [
      'import sys, json, numpy as np',
      `sys.path.insert(0, ${JSON.stringify(path.join(repoRoot, 'models'))})`,
      'from danceanyway.eval.foot_shape import FootShape, foot_bones, shape_feet',
      'spec = json.load(open(sys.argv[1]))',
      'p = np.frombuffer(sys.stdin.buffer.read(), dtype="<f4").reshape(-1, len(spec["boneChildren"]), 3)',
      'out = shape_feet(p, foot_bones(spec["joints"], spec["boneChildren"], spec["boneLengths"]), FootShape.from_spec(spec))',
      'sys.stdout.buffer.write(out.astype("<f4").tobytes())',
    ].join('\n');
    const input = Buffer.from(poses.buffer, poses.byteOffset, poses.byteLength);
    const out = execFileSync(requirePython(), ['-c', script, specFile], { input });
    const reference = new Float32Array(out.buffer, out.byteOffset, out.byteLength / 4);
    const changed = shapeFeet(poses, B, feet, shape);
    expect(changed).toBeGreaterThan(100); // random feet are mostly out of shape
    let worst = 0;
    for (let i = 0; i < poses.length; i++) worst = Math.max(worst, Math.abs(poses[i] - reference[i]));
    expect(worst).toBeLessThan(1e-5);
  });
});
