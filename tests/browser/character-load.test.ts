import { afterAll, beforeAll, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { openPage, startAppServer, type BrowserSession } from '../helpers/browser.ts';
import { largestPointMove } from '../helpers/dance-motion.ts';

let server: ViteDevServer;
let session: BrowserSession;

beforeAll(async () => {
  const started = await startAppServer();
  server = started.server;
  session = await openPage(`${started.url}dev/character.html`);
  await session.page.waitForFunction(() => document.getElementById('status')?.textContent === 'ready', undefined, { timeout: 90_000 });
});
afterAll(async () => {
  await session?.close();
  await server?.close();
});

test('a GLB with mixamorig: bones under a 0.01 Armature loads and retargets within 2°', async () => {
  const result = await session.page.evaluate(() => window.characterHarness!.glbRoundTrip());
  console.log(`GLB fixture: max FK direction error ${result.worstDegrees.toExponential(2)}°`);
  expect(result.kind).toBe('gltf');
  expect(result.name).toBe('fixture');
  expect(result.worstDegrees).toBeLessThan(2);
  expect(result.hipsY).toBeGreaterThan(0.5); // placed on the floor at the rig's own size
  expect(session.problems.list).toEqual([]);
});

test('a rig in centimetres without a scaling node is brought to human size', async () => {
  const result = await session.page.evaluate(() => window.characterHarness!.glbRoundTrip(100));
  expect(result.worstDegrees).toBeLessThan(2);
  expect(result.hipsY).toBeGreaterThan(0.7); // the posed hips at human height, not 100 m up
  expect(result.hipsY).toBeLessThan(1.3);
});

test.each([1, 0] as const)('a VRM %i.x humanoid loads through three-vrm and retargets within 2°', async (version) => {
  const result = await session.page.evaluate((v) => window.characterHarness!.vrmRoundTrip(v), version);
  console.log(`VRM ${version}.x fixture: max FK direction error ${result.worstDegrees.toExponential(2)}°`);
  expect(result.kind).toBe('vrm');
  expect(result.name).toBe('Fixture dancer');
  expect(result.worstDegrees).toBeLessThan(2);
});

test('malformed files give clear errors, never a crash', async () => {
  const { page } = session;
  const error = (bytes: number[], name: string) => page.evaluate(([b, n]) => window.characterHarness!.loadError(b, n), [bytes, name] as const);
  const glbHeader = [0x67, 0x6c, 0x54, 0x46, 2, 0, 0, 0, 40, 0, 0, 0];
  expect(await error([...glbHeader, ...new Array(28).fill(7)], 'broken.glb')).toMatch(/CharacterLoadError: Could not read "broken.glb" as glTF/);
  expect(await error([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13], 'noise.vrm')).toMatch(/not a binary glTF/);
  expect(await error([...new TextEncoder().encode('{"asset": {"version": "2.0"}, "buffers": [{"uri": "body.bin", "byteLength": 4}]}')], 'split.gltf')).toMatch(/refers to separate files \(body\.bin\)/);
  expect(await error([...new TextEncoder().encode('{ not json at all')], 'bad.gltf')).toMatch(/not valid glTF JSON/);
  expect(await error([1, 2, 3], 'dancer.fbx')).toMatch(/Drop a \.glb, \.gltf, \.vrm file/);
  const noBones = [...new TextEncoder().encode('{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": "Hips"}]}')];
  expect(await error(noBones, 'empty.gltf')).toMatch(/MissingBonesError: "empty.gltf" lacks the humanoid bones Spine, Neck, Head/);
  expect(session.problems.list).toEqual([]);
});

test('a dropped rig shows in the view and dances', async () => {
  const { page } = session;
  await page.evaluate(() => window.characterHarness!.showGlbFixture());
  const coverage = await page.evaluate(() => window.characterHarness!.characterCoverage(1.0));
  expect(coverage).toBeGreaterThan(0.01); // its skinned cylinders and their shadow
  // It dances: the rig's own bones move between two song times.
  const [a, b] = await page.evaluate(() => [window.characterHarness!.bonePositionsAt(1.0), window.characterHarness!.bonePositionsAt(1.3)]);
  expect(a.length).toBeGreaterThan(3 * 10);
  expect(largestPointMove(a, b)).toBeGreaterThan(0.03);
  await page.locator('#stage').screenshot({ path: path.join(tmpdir(), 'danceanyway-glb-rig.png') });
  expect(session.problems.list).toEqual([]);
});
