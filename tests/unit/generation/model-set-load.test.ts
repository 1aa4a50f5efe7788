// startModelSet: each network's verified bytes as it arrives, so the engine creates a
// session from the first one while the others load; the whole set and its errors as before.
import path from 'node:path';
import { expect, test } from 'vitest';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { loadModelSet, startModelSet, type ModelSource } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { JOURNEY_MARK_PREFIX } from '../../../web/util/journey-marks.ts';
import { repoRoot } from '../../helpers/browser.ts';

const shipped = folderModelSource(path.join(repoRoot, 'public/models'));

/** The shipped set with rps.onnx held back until `release` (or replaced by `corrupt`). */
function heldBack(corrupt = false): { source: ModelSource; release: () => void; rpsRead: Promise<void> } {
  let release!: () => void;
  const gate = new Promise<void>((resolve) => (release = resolve));
  let read!: () => void;
  const rpsRead = new Promise<void>((resolve) => (read = resolve));
  const source: ModelSource = {
    ...shipped,
    readBytes: async (file) => {
      if (file !== 'rps.onnx') return shipped.readBytes(file);
      read();
      await gate;
      return corrupt ? new Uint8Array([1, 2, 3]) : shipped.readBytes(file);
    },
  };
  return { source, release, rpsRead };
}

const settled = async (p: Promise<unknown>): Promise<boolean> => {
  let done = false;
  void p.then(() => (done = true), () => (done = true));
  await new Promise((r) => setTimeout(r, 50));
  return done;
};

test('a network is handed on as soon as it is verified, the set once all three are', async () => {
  const { source, release, rpsRead } = heldBack();
  const load = await startModelSet(source);
  await rpsRead;
  const bps = await load.bytes.bps;
  expect(bps.byteLength).toBe(load.spec.models.bps.bytes);
  await load.bytes.traj;
  expect(await settled(load.bytes.rps)).toBe(false);
  expect(await settled(load.set)).toBe(false);
  release();
  const set = await load.set;
  await load.stored;
  const whole = await loadModelSet(shipped);
  expect(set.origins).toEqual({ bps: 'file', rps: 'file', traj: 'file' });
  for (const name of ['bps', 'rps', 'traj'] as const) expect(Buffer.from(set.bytes[name]).equals(Buffer.from(whole.bytes[name]))).toBe(true);
});

test('the engine starts on a set still loading: sessions before the last network arrives, the same dance', async () => {
  const { source, release, rpsRead } = heldBack();
  const load = await startModelSet(source);
  performance.clearMarks();
  const engine = GenerationEngine.create(load);
  await rpsRead;
  // The runtime starts and the bps session is created (its journey mark) while rps is held back.
  const marked = (name: string): boolean => performance.getEntriesByName(`${JOURNEY_MARK_PREFIX}gen:session:${name}`).length > 0;
  for (let i = 0; i < 600 && !marked('bps.onnx'); i++) await new Promise((r) => setTimeout(r, 50));
  expect(marked('bps.onnx')).toBe(true);
  expect(marked('rps.onnx')).toBe(false);
  expect(await settled(engine)).toBe(false);
  release();
  const streamed = await engine;
  const loaded = await GenerationEngine.create(await loadModelSet(shipped));
  try {
    const song = { motion: new Float32Array(120 * 73).map((_, i) => Math.sin(i * 0.37)), beatTimesSeconds: Float32Array.from([0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5, 5.5, 6, 6.5, 7, 7.5, 8, 8.5, 9, 9.5, 10, 10.5, 11, 11.5]), durationSeconds: 12 };
    const a = await streamed.generate(song, { seed: 3 });
    const b = await loaded.generate(song, { seed: 3 });
    expect(a.frameCount).toBe(120);
    expect(Array.from(a.positions)).toEqual(Array.from(b.positions));
  } finally {
    await streamed.dispose();
    await loaded.dispose();
  }
});

test('a network that fails its check fails the set and the engine with its own message', async () => {
  const { source, release } = heldBack(true);
  const load = await startModelSet(source);
  const engine = GenerationEngine.create(load);
  release();
  await expect(load.set).rejects.toThrow(/rps\.onnx/);
  await expect(engine).rejects.toThrow(/rps\.onnx/);
  await expect(engine).rejects.not.toThrow(/No ONNX backend/);
  await load.stored;
});
