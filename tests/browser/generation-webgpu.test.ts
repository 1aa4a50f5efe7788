// Backend selection with a WebGPU adapter present: headless Chromium with
// --enable-unsafe-webgpu gives SwiftShader, a software (fallback) adapter.
import { afterAll, beforeAll, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { startAppServer } from '../helpers/browser.ts';
import { openHarness, type ClientModule, type HarnessSession } from './generation-harness.ts';

let server: ViteDevServer;
let session: HarnessSession;
/** onnxruntime .wasm files the page's workers fetched (basenames), in order. */
const wasmFetched: string[] = [];

beforeAll(async () => {
  const started = await startAppServer();
  server = started.server;
  session = await openHarness(started.url, { webgpu: true });
  session.page.on('request', (request) => {
    const file = new URL(request.url()).pathname.split('/').pop() ?? '';
    if (file.endsWith('.wasm')) wasmFetched.push(file);
  });
});
afterAll(async () => {
  await session?.close();
  await server?.close();
});

async function open(allowSoftwareWebGPU: boolean, fixture: boolean) {
  return session.evaluate(
    async ({ allow, check }) => {
      const { DanceGenerator } = (window as unknown as { danceClient: ClientModule }).danceClient;
      const generator = await DanceGenerator.create({ cacheName: null, allowSoftwareWebGPU: allow });
      try {
        return { backend: generator.backend, fixture: check ? await generator.checkFixture() : {} };
      } finally {
        await generator.dispose();
      }
    },
    { allow: allowSoftwareWebGPU, check: fixture },
  );
}

test('a software WebGPU adapter is passed over for WASM, and the reason reported', async () => {
  wasmFetched.length = 0;
  const { backend } = await open(false, false);
  // The plain WASM build (14 MB), not the WebGPU one (28 MB) that WASM alone does not need.
  expect(wasmFetched).toEqual(['ort-wasm-simd-threaded.wasm']);
  expect(backend.backend).toBe('wasm');
  expect(backend.fallbacks).toEqual([{ backend: 'webgpu', reason: 'the only WebGPU adapter is a software fallback (google swiftshader), slower than WASM' }]);
  expect(session.problems.list).toEqual([]);
}, 240_000);

test('on WebGPU (SwiftShader, when allowed) the networks reproduce the fixture within 1e-3', async () => {
  wasmFetched.length = 0;
  const { backend, fixture } = await open(true, true);
  expect(backend).toEqual({ backend: 'webgpu', fallbacks: [] });
  expect(wasmFetched).toEqual(['ort-wasm-simd-threaded.jsep.wasm']);
  console.log(`browser fixture parity (WebGPU, SwiftShader): ${JSON.stringify(fixture)}`);
  expect(Object.keys(fixture).sort()).toEqual(['bps.beat_poses', 'rps.poses_out', 'traj.root_disp']);
  for (const d of Object.values(fixture)) expect(d).toBeLessThan(1e-3);
  // ORT's warnings (shape ops on the CPU) are silenced: nothing reaches the console.
  expect(session.problems.list).toEqual([]);
}, 400_000);
