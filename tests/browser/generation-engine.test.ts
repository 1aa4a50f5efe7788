// The generation engine in headless Chromium: a Web Worker running onnxruntime-web on
// the shipped models (public/models), driven through the app's facade (client.ts).
import { afterAll, beforeAll, expect, test } from 'vitest';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { ViteDevServer } from 'vite';
import { repoRoot, startAppServer } from '../helpers/browser.ts';
import { openHarness, type ClientModule, type HarnessSession } from './generation-harness.ts';
import { GenerationEngine, type SongFeatures } from '../../web/generation/engine.ts';
import { loadModelSet } from '../../web/generation/model-store.ts';
import { folderModelSource } from '../../web/generation/node-source.ts';
import { python, syntheticSong, writeFeatureFolder } from '../unit/generation/fixtures.ts';
import { WarpGrid } from '../helpers/warp-grid.ts';

const modelDir = path.join(repoRoot, 'public/models');

let server: ViteDevServer;
let url: string;
let session: HarnessSession;

beforeAll(async () => {
  ({ server, url } = await startAppServer());
  // The harness page loads the facade alone; the app page would start its own generator.
  session = await openHarness(url);
});
afterAll(async () => {
  await session?.close();
  await server?.close();
});

interface PageRun {
  backend: { backend: string; fallbacks: { backend: string; reason: string }[] };
  origins: Record<string, string>;
  fixture: Record<string, number>;
  positions: number[];
  firstWindowMs: number;
  totalMs: number;
  windowsSeen: number;
  frameCountAtFirst: number;
  longTasks: number[];
  /** With `cancelCheck`: ms from cancelling a running 3-min job to a short job being done. */
  cancelToNextDoneMs: number;
}

/** Creates a generator in the page, optionally checks the fixture, generates one song. */
async function runInPage(session: HarnessSession, song: SongFeatures, options: { seed: number; fixture: boolean; cacheName: string | null; cancelCheck?: boolean }): Promise<PageRun> {
  return session.evaluate(
    async ({ motion, beats, duration, seed, fixture, cacheName, cancelCheck }) => {
      const { DanceGenerator } = (window as unknown as { danceClient: ClientModule }).danceClient;
      const generator = await DanceGenerator.create({ modelsUrl: '/models/', cacheName });
      try {
        const fixtureDiffs = fixture ? await generator.checkFixture() : {};
        const longTasks: number[] = [];
        const observer = new PerformanceObserver((list) => {
          for (const entry of list.getEntries()) longTasks.push(entry.duration);
        });
        observer.observe({ type: 'longtask' });
        const t0 = performance.now();
        let windowsSeen = 0;
        const job = generator.generate(
          { durationSeconds: duration, beatTimesSeconds: beats, motion: Float32Array.from(motion) },
          { seed, onWindow: () => windowsSeen++ },
        );
        const first = await job.firstWindow;
        const firstWindowMs = performance.now() - t0;
        const frameCountAtFirst = first.frameCount;
        const done = await job.done;
        const totalMs = performance.now() - t0;
        // Let the observer deliver entries of the last task before reading them.
        await new Promise((resolve) => setTimeout(resolve, 50));
        observer.disconnect();
        let cancelToNextDoneMs = -1;
        if (cancelCheck) {
          const song = { durationSeconds: duration, beatTimesSeconds: beats, motion: Float32Array.from(motion) };
          const long = generator.generate(song, { seed });
          await long.firstWindow;
          const t1 = performance.now();
          long.cancel();
          const cancelled = await long.done.then(() => 'finished', (e: Error) => e.name);
          const short = generator.generate({ ...song, durationSeconds: 3, motion: song.motion.slice(0, 30 * 73) }, { seed });
          await short.done;
          cancelToNextDoneMs = cancelled === 'AbortError' ? performance.now() - t1 : -2;
        }
        return {
          backend: { backend: generator.backend.backend, fallbacks: [...generator.backend.fallbacks] },
          origins: { ...generator.modelOrigins },
          fixture: fixtureDiffs,
          positions: Array.from(done.positions),
          firstWindowMs,
          totalMs,
          windowsSeen,
          frameCountAtFirst,
          longTasks,
          cancelToNextDoneMs,
        };
      } finally {
        await generator.dispose();
      }
    },
    { motion: Array.from(song.motion), beats: Array.from(song.beatTimesSeconds), duration: song.durationSeconds, ...options },
  );
}

function maxAbsDiff(a: ArrayLike<number>, b: ArrayLike<number>): number {
  expect(a.length).toBe(b.length);
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i] - b[i]));
  return m;
}

test('WASM in a worker: WebGPU fallback reported, fixture and engine parity with Node and Python', async () => {
  const song = syntheticSong(190, 128);
  const run = await runInPage(session, song, { seed: 4, fixture: true, cacheName: null });
  // Headless Chromium without --enable-unsafe-webgpu has no WebGPU adapter.
  expect(run.backend.backend).toBe('wasm');
  expect(run.backend.fallbacks).toHaveLength(1);
  expect(run.backend.fallbacks[0].backend).toBe('webgpu');
  expect(run.backend.fallbacks[0].reason).toMatch(/navigator\.gpu|adapter/);
  console.log(`browser fixture parity (WASM): ${JSON.stringify(run.fixture)}`);
  expect(Object.keys(run.fixture).sort()).toEqual(['bps.beat_poses', 'rps.poses_out', 'traj.root_disp']);
  for (const d of Object.values(run.fixture)) expect(d).toBeLessThan(1e-3);

  const engine = await GenerationEngine.create(await loadModelSet(folderModelSource(modelDir)));
  const node = await engine.generate(song, { seed: 4 });
  await engine.dispose();
  const out = path.join(mkdtempSync(path.join(tmpdir(), 'dance-ref-')), 'positions.f32');
  execFileSync(python, [path.join(repoRoot, 'bench/reference_generate.py'), '--models', modelDir, '--features', writeFeatureFolder(song), '--out', out, '--seed', '4']);
  const buf = readFileSync(out);
  const reference = new Float32Array(buf.buffer, buf.byteOffset, buf.byteLength / 4);
  const vsNode = maxAbsDiff(run.positions, node.positions);
  const vsPython = maxAbsDiff(run.positions, reference);
  console.log(`browser engine vs Node ${vsNode.toExponential(2)} m, vs Python ${vsPython.toExponential(2)} m`);
  expect(vsNode).toBeLessThan(1e-3);
  expect(vsPython).toBeLessThan(1e-3);
  expect(session.problems.list).toEqual([]);
}, 240_000);

test('a 3-minute song streams window by window with no long task on the page, and a cancel stops it', async () => {
  const song = syntheticSong(1800, 120);
  const run = await runInPage(session, song, { seed: 1, fixture: false, cacheName: null, cancelCheck: true });
  console.log(`browser WASM, 3-min song: first window ${run.firstWindowMs.toFixed(0)} ms, whole ${run.totalMs.toFixed(0)} ms; long tasks ${JSON.stringify(run.longTasks)}; cancel → next job done ${run.cancelToNextDoneMs.toFixed(0)} ms`);
  // Cancelling stops the worker within a window: the next (1-window) job does not wait for the song.
  expect(run.cancelToNextDoneMs).toBeGreaterThan(0);
  expect(run.cancelToNextDoneMs).toBeLessThan(run.totalMs / 4);
  // 36 windows on the song's own grid; more when the shipped spec warps a 120 BPM song
  // faster (tests/helpers/warp-grid.ts).
  const grid = new WarpGrid(Array.from(song.beatTimesSeconds), 1800);
  expect(run.windowsSeen).toBe(grid.windowCount());
  expect(run.frameCountAtFirst).toBe(grid.framesAfterFirstWindow());
  expect(run.firstWindowMs).toBeLessThan(run.totalMs / 4);
  expect(run.longTasks).toEqual([]);
  // The last frame is written: finite, and no coordinate left at 0 but the lowest foot
  // point's height (the engine puts it on the floor, y = 0).
  const last = run.positions.slice(-69);
  expect(last.every(Number.isFinite)).toBe(true);
  expect(last.filter((v) => v === 0).length).toBeLessThanOrEqual(1);
  expect(session.problems.list).toEqual([]);
}, 240_000);

test('the networks are cached by hash: a later visit reads Cache Storage, a damaged copy is fetched again', async () => {
  const song = syntheticSong(40, 0);
  await session.page.evaluate(() => caches.delete('generation-test-cache'));
  const first = await runInPage(session, song, { seed: 0, fixture: false, cacheName: 'generation-test-cache' });
  expect(first.origins).toEqual({ bps: 'network', rps: 'network', traj: 'network' });
  await session.page.reload();
  const again = await runInPage(session, song, { seed: 0, fixture: false, cacheName: 'generation-test-cache' });
  expect(again.origins).toEqual({ bps: 'cache', rps: 'cache', traj: 'cache' });
  const spec = JSON.parse(readFileSync(path.join(modelDir, 'spec.json'), 'utf8')) as { models: { bps: { sha256: string } } };
  await session.page.evaluate(async (sha) => {
    const cache = await caches.open('generation-test-cache');
    await cache.put(new URL(`/__danceanyway-model-cache/${sha}.onnx`, location.href).href, new Response('not a model'));
  }, spec.models.bps.sha256);
  const repaired = await runInPage(session, song, { seed: 0, fixture: false, cacheName: 'generation-test-cache' });
  expect(repaired.origins).toEqual({ bps: 'network', rps: 'cache', traj: 'cache' });
  expect(maxAbsDiff(repaired.positions, again.positions)).toBe(0);
  expect(maxAbsDiff(first.positions, again.positions)).toBe(0);
  expect(session.problems.list).toEqual([]);
}, 240_000);

test('a corrupt model file is refused with a message naming the file', async () => {
  await session.page.route('**/models/traj.onnx', (route) => route.fulfill({ status: 200, body: Buffer.from('corrupt') }));
  try {
    const message = await session.evaluate(async () => {
      const { DanceGenerator } = (window as unknown as { danceClient: ClientModule }).danceClient;
      return DanceGenerator.create({ modelsUrl: '/models/', cacheName: null }).then(
        () => 'opened',
        (error: Error) => error.message,
      );
    }, null);
    expect(message).toMatch(/^traj\.onnx: field "models\.traj\.bytes": expected \d+ bytes, got 7 bytes/);
  } finally {
    await session.page.unroute('**/models/traj.onnx');
  }
});

test('with the trajectory worker (startHelpers) a song\'s dance is the same, bit for bit, and the worker did run', async () => {
  const song = syntheticSong(600, 120);
  const result = await session.evaluate(
    async ({ motion, beats, duration }) => {
      const { DanceGenerator } = (window as unknown as { danceClient: ClientModule }).danceClient;
      const features = (): { durationSeconds: number; beatTimesSeconds: Float64Array; motion: Float32Array } => ({ durationSeconds: duration, beatTimesSeconds: Float64Array.from(beats), motion: Float32Array.from(motion) });
      const alone = await DanceGenerator.create({ modelsUrl: '/models/', cacheName: null });
      const helped = await DanceGenerator.create({ modelsUrl: '/models/', cacheName: null });
      (window as unknown as { generators: unknown[] }).generators = [alone, helped];
      const a = await alone.generate(features(), { seed: 7 }).done;
      helped.startHelpers({ load: true });
      // The trajectory worker compiles its runtime on this idle page.
      await new Promise((resolve) => setTimeout(resolve, 4000));
      const trajMs: number[] = [];
      const b = await helped.generate(features(), { seed: 7, onWindow: (w) => trajMs.push(w.timings.trajMs) }).done;
      let differing = 0;
      for (let i = 0; i < a.positions.length; i++) if (!Object.is(a.positions[i], b.positions[i])) differing++;
      return { frames: [a.frameCount, b.frameCount], length: [a.positions.length, b.positions.length], differing, windows: trajMs.length };
    },
    { motion: Array.from(song.motion), beats: Array.from(song.beatTimesSeconds), duration: song.durationSeconds },
  );
  expect(result.frames[0]).toBeGreaterThan(500);
  expect(result.frames[1]).toBe(result.frames[0]);
  expect(result.length[1]).toBe(result.length[0]);
  expect(result.differing).toBe(0);
  expect(result.windows).toBeGreaterThan(5);
  // Started by the generation worker: a worker of the page's own, from its own origin.
  const workers = session.page.workers().map((w) => w.url());
  await session.page.evaluate(async () => {
    for (const g of (window as unknown as { generators: { dispose(): Promise<void> }[] }).generators) await g.dispose();
  });
  expect(workers.some((u) => /traj\.worker/.test(u)), workers.join(', ')).toBe(true);
  expect(session.problems.list).toEqual([]);
}, 240_000);
