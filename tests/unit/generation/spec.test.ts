import { beforeAll, describe, expect, test } from 'vitest';
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { parseGenerationSpec, SpecError } from '../../../web/generation/spec.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { GaussianNoise, Mulberry32 } from '../../../web/generation/prng.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { makeTinyModels, python } from './fixtures.ts';

let dir: string;
let specJson: Record<string, unknown>;

beforeAll(() => {
  dir = makeTinyModels();
  specJson = JSON.parse(readFileSync(path.join(dir, 'spec.json'), 'utf8')) as Record<string, unknown>;
}, 60_000);

const clone = (): Record<string, any> => JSON.parse(JSON.stringify(specJson)) as Record<string, any>; // eslint-disable-line @typescript-eslint/no-explicit-any

function specError(json: unknown): SpecError {
  try {
    parseGenerationSpec(json, 'spec.json');
  } catch (error) {
    if (error instanceof SpecError) return error;
    throw error;
  }
  throw new Error('expected a SpecError');
}

describe('spec.json checking', () => {
  test('accepts the exported contract', () => {
    const spec = parseGenerationSpec(specJson);
    expect(spec.windowFrames).toBe(70);
    expect(spec.models.bps.inputs.map((i) => i.name)).toEqual(['audio', 'beat_frames', 'beat_mask', 'seed_poses', 'seed_beat_mask', 'noise']);
  });

  test('errors name the file, the field, what was expected and what was found', () => {
    const missing = clone();
    delete missing.boneLengths;
    expect(specError(missing).message).toBe('spec.json: field "boneLengths": expected an array of length 22, got nothing (missing)');

    const renamed = clone();
    renamed.models.rps.inputs[2].name = 'mask';
    const e = specError(renamed);
    expect(e.field).toBe('models.rps.inputs');
    expect(e.expected).toContain('pose_mask');
    expect(e.actual).toContain('mask');

    const shape = clone();
    shape.models.traj.outputs[0].shape = ['B', 70, 2];
    expect(specError(shape).message).toBe('spec.json: field "models.traj.outputs[0] (root_disp).shape": expected ["B", 70, 3], got ["B", 70, 2]');

    const hop = clone();
    hop.hopFrames = 40;
    expect(specError(hop).message).toContain('"hopFrames": expected windowFrames − seedFrames = 50, got number 40');
  });

  test('a corrupt or truncated model file is a clear error', async () => {
    const bytes = readFileSync(path.join(dir, 'rps.onnx'));
    const flipped = Buffer.from(bytes);
    flipped[flipped.length >> 1] ^= 0xff;
    writeFileSync(path.join(dir, 'rps.onnx'), flipped);
    await expect(loadModelSet(folderModelSource(dir))).rejects.toThrow(/^rps\.onnx: field "models\.rps\.sha256": expected [0-9a-f]{64}, got [0-9a-f]{64} \(corrupt or different model file\)$/);
    writeFileSync(path.join(dir, 'rps.onnx'), bytes.subarray(0, 100));
    await expect(loadModelSet(folderModelSource(dir))).rejects.toThrow(/expected \d+ bytes, got 100 bytes/);
    writeFileSync(path.join(dir, 'rps.onnx'), bytes);
  });

  test('a graph whose inputs differ from its spec entry is refused by name', async () => {
    // A second tiny set with 6-d noise: its traj graph is fine, its bps graph is not what this spec says.
    const other = makeTinyModels(['--noise-bps', '6']);
    const set = await loadModelSet(folderModelSource(dir));
    const otherBps = readFileSync(path.join(other, 'bps.onnx'));
    const forged = { ...set, bytes: { ...set.bytes, bps: new Uint8Array(otherBps) } };
    await expect(GenerationEngine.create(forged)).rejects.toThrow(
      'bps.onnx: field "models.bps.inputs (the ONNX graph)[5] (noise).shape": expected ["B", 20, 4], got ["B", 20, 6]',
    );
  });

  test('missing model files say what to do', async () => {
    await expect(loadModelSet(folderModelSource(path.join(dir, 'nowhere')))).rejects.toThrow(/does not exist\. Export the model set/);
  });
});

describe('seeded noise', () => {
  test('is the same stream as the Python reference, bit for bit in float32', () => {
    const code = [
      'import sys, json; sys.path.insert(0, "bench")',
      'from reference_generate import GaussianNoise, Mulberry32',
      'u = Mulberry32(123456789); g = GaussianNoise(-5)',
      'print(json.dumps([[u.next_uniform() for _ in range(5)], g.array((1000,)).tolist()]))',
    ].join('\n');
    const [uniform, gauss] = JSON.parse(execFileSync(python, ['-c', code], { cwd: repoRoot }).toString()) as [number[], number[]];
    const u = new Mulberry32(123456789);
    expect(uniform.map(() => u.nextUniform())).toEqual(uniform);
    const g = new GaussianNoise(-5).fill(new Float32Array(1000));
    expect(Array.from(g)).toEqual(gauss);
  });

  test('is standard normal', () => {
    const x = new GaussianNoise(42).fill(new Float32Array(100_000));
    const mean = x.reduce((a, b) => a + b, 0) / x.length;
    const variance = x.reduce((a, b) => a + (b - mean) ** 2, 0) / x.length;
    expect(Math.abs(mean)).toBeLessThan(0.02);
    expect(Math.abs(variance - 1)).toBeLessThan(0.02);
  });
});
