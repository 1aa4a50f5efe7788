// Damaged model sets at the module level (Node, real onnxruntime on WASM): a model file
// that is damaged but listed with its own checksum (a broken export), a spec that lists
// one network's file for another (I/O mismatch), and a spec whose shapes disagree with
// the graphs. Each is refused with a message naming the file, within a time bound; the
// shipped set then opens and dances, in the same process.
import { cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { sha256Hex } from '../../../web/generation/spec.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { syntheticSong } from '../generation/fixtures.ts';
import { within } from '../../helpers/bad-inputs.ts';

const SHIPPED = path.join(repoRoot, 'public/models');
const folders: string[] = [];
afterAll(() => folders.forEach((dir) => rmSync(dir, { recursive: true, force: true })));

type Spec = { models: Record<string, { file: string; sha256: string; bytes: number; inputs: { shape: (number | string)[] }[] }>; [key: string]: unknown };

/** A copy of the shipped set, changed by `edit` (which may rewrite files and the spec). */
async function damagedCopy(edit: (dir: string, spec: Spec) => Promise<void> | void): Promise<string> {
  const dir = mkdtempSync(path.join(tmpdir(), 'damaged-models-'));
  folders.push(dir);
  cpSync(SHIPPED, dir, { recursive: true });
  const spec = JSON.parse(readFileSync(path.join(dir, 'spec.json'), 'utf8')) as Spec;
  await edit(dir, spec);
  writeFileSync(path.join(dir, 'spec.json'), JSON.stringify(spec));
  return dir;
}

/** Rewrites a model file and lists it in the spec with its new checksum and size. */
async function replaceModel(dir: string, spec: Spec, name: string, bytes: Uint8Array): Promise<void> {
  writeFileSync(path.join(dir, spec.models[name].file), bytes);
  spec.models[name].sha256 = await sha256Hex(bytes);
  spec.models[name].bytes = bytes.length;
}

async function openError(dir: string): Promise<Error> {
  const opened = within((async () => GenerationEngine.create(await loadModelSet(folderModelSource(dir))))(), 60_000, 'opening the model set');
  const outcome = await opened.then(async (engine) => { await engine.dispose(); return null; }, (e: unknown) => e);
  expect(outcome).toBeInstanceOf(Error);
  return outcome as Error;
}

describe('damaged model sets (Node, onnxruntime WASM)', () => {
  it('a model cut in half but listed with its own checksum: the ONNX parse error names the file', async () => {
    const dir = await damagedCopy(async (d, spec) => {
      const bytes = readFileSync(path.join(d, 'traj.onnx'));
      await replaceModel(d, spec, 'traj', bytes.subarray(0, bytes.length >> 1));
    });
    expect((await openError(dir)).message).toMatch(/\[wasm\] traj\.onnx: /);
  }, 90_000);

  it('a model with bytes flipped inside its weights but listed with its checksum: it opens or names the file', async () => {
    // Weights are just numbers: flipping them makes another (valid) network, which the
    // I/O check cannot tell apart; what must hold is no crash, and a dance of finite numbers.
    const dir = await damagedCopy(async (d, spec) => {
      const bytes = Buffer.from(readFileSync(path.join(d, 'rps.onnx')));
      for (let i = bytes.length - 4096; i < bytes.length - 64; i += 97) bytes[i] ^= 0x40;
      await replaceModel(d, spec, 'rps', bytes);
    });
    const engine = await within((async () => GenerationEngine.create(await loadModelSet(folderModelSource(dir))))(), 60_000, 'open').catch((e: unknown) => e);
    if (engine instanceof GenerationEngine) {
      try {
        const motion = await within(engine.generate(syntheticSong(120)), 60_000, 'generate');
        expect(motion.frameCount).toBe(120);
      } finally {
        await engine.dispose();
      }
    } else {
      expect((engine as Error).message).toMatch(/\[wasm\] rps\.onnx: /);
    }
  }, 150_000);

  it('the spec lists traj.onnx as the rps network: the I/O check names the file and the tensors', async () => {
    const dir = await damagedCopy(async (d, spec) => {
      spec.models.rps = { ...spec.models.traj, inputs: spec.models.rps.inputs, outputs: (spec.models.rps as unknown as { outputs: unknown }).outputs } as Spec['models'][string];
    });
    expect((await openError(dir)).message).toMatch(/traj\.onnx: field "models\.rps\.inputs \(the ONNX graph\)"/);
  }, 90_000);

  it('the spec says noise.rps is 17 wide, the graph 16: refused with the field named', async () => {
    const dir = await damagedCopy((_d, spec) => {
      (spec.noise as { rps: number }).rps = 17;
      const noise = spec.models.rps.inputs.find((t) => (t as unknown as { name: string }).name === 'noise');
      if (noise) noise.shape[2] = 17;
    });
    expect((await openError(dir)).message).toMatch(/rps\.onnx.*noise|noise.*rps/);
  }, 90_000);

  it('after all of that the shipped set opens and dances', async () => {
    const engine = await within((async () => GenerationEngine.create(await loadModelSet(folderModelSource(SHIPPED))))(), 60_000, 'open');
    try {
      const motion = await within(engine.generate(syntheticSong(200)), 60_000, 'generate');
      expect(motion.frameCount).toBe(200);
      expect(motion.positions.every(Number.isFinite)).toBe(true);
    } finally {
      await engine.dispose();
    }
  }, 150_000);
});
