import { afterAll, beforeAll, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { openPage, startAppServer, type BrowserSession } from '../helpers/browser.ts';
import { largestPointMove, proceduralDance } from '../helpers/dance-motion.ts';
import { isSoftwareRenderer } from '../../web/render/software-gl.ts';
import { SOFTWARE_RENDER_SCALE } from '../../web/render/stage.ts';

let server: ViteDevServer;
let session: BrowserSession;

beforeAll(async () => {
  const started = await startAppServer();
  server = started.server;
  session = await openPage(`${started.url}dev/character.html`, { extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
  await session.page.waitForFunction(() => document.getElementById('status')?.textContent === 'ready', undefined, { timeout: 90_000 });
});
afterAll(async () => {
  await session?.close();
  await server?.close();
});

test('the default character is drawn, on the floor with a shadow, and moves between two times', async () => {
  const { page } = session;
  const coverage = await page.evaluate(() => window.characterHarness!.characterCoverage(1.0));
  // A standing figure in a 640×480 frame at this distance: a few percent, not the whole frame.
  expect(coverage).toBeGreaterThan(0.03);
  expect(coverage).toBeLessThan(0.5);
  await page.evaluate(() => window.characterHarness!.renderAt(1.0, 'a'));
  await page.locator('#stage').screenshot({ path: path.join(tmpdir(), 'danceanyway-character-1.0s.png') });
  await page.evaluate(() => window.characterHarness!.renderAt(1.25, 'b'));
  await page.locator('#stage').screenshot({ path: path.join(tmpdir(), 'danceanyway-character-1.25s.png') });
  // It moves: its bones are elsewhere a quarter second later (what the animator computed).
  const [at1, at125] = await page.evaluate(() => [window.characterHarness!.bonePositionsAt(1.0), window.characterHarness!.bonePositionsAt(1.25)]);
  expect(at1.length).toBeGreaterThan(3 * 15);
  expect(largestPointMove(at1, at125)).toBeGreaterThan(0.03);
  await page.evaluate(() => window.characterHarness!.renderAt(1.0, 'a2'));
  const same = await page.evaluate(() => window.characterHarness!.differingFraction('a', 'a2'));
  expect(same).toBe(0); // the same song time draws the same frame
  expect(session.problems.list).toEqual([]);
});

test('where WebGL is software-rendered the stage draws without multisampling, a 1024² shadow map and half the pixels a side; with a GPU at full quality', async () => {
  const quality = await session.page.evaluate(() => window.characterHarness!.stageQuality());
  const software = isSoftwareRenderer(quality.renderer);
  // The harness's own view is given pixel ratio 1 (its screenshots are compared pixel by pixel).
  expect(quality).toEqual({ renderer: quality.renderer, antialias: !software, shadowMapSize: software ? 1024 : 2048, pixelRatio: 1 });
  // Options given by the caller win over the probe (the bench's full-quality case).
  const full = await session.page.evaluate(() => window.characterHarness!.frameCosts({ antialias: true, shadowMapSize: 2048, pixelRatio: 1 }, 2));
  expect(full.quality).toEqual({ antialias: true, shadowMapSize: 2048, pixelRatio: 1 });
  expect(full.costs).toHaveLength(2);
  expect(full.costs.every((ms) => ms > 0)).toBe(true);
  // Left to the stage, as in the app (the headless window's own ratio is 1).
  const own = await session.page.evaluate(() => window.characterHarness!.frameCosts({}, 2));
  expect(own.quality).toEqual({ antialias: !software, shadowMapSize: software ? 1024 : 2048, pixelRatio: software ? SOFTWARE_RENDER_SCALE : 1 });
});

test('the stick figure toggle shows the joints instead of the mesh', async () => {
  const { page } = session;
  await page.evaluate(() => window.characterHarness!.renderAt(2.0, 'mesh'));
  await page.evaluate(() => window.characterHarness!.setStickFigure(true));
  await page.evaluate(() => window.characterHarness!.renderAt(2.0, 'stick'));
  await page.locator('#stage').screenshot({ path: path.join(tmpdir(), 'danceanyway-stick-2.0s.png') });
  const stickCoverage = await page.evaluate(() => window.characterHarness!.characterCoverage(2.0));
  await page.evaluate(() => window.characterHarness!.setStickFigure(false));
  const meshCoverage = await page.evaluate(() => window.characterHarness!.characterCoverage(2.0));
  expect(await page.evaluate(() => window.characterHarness!.differingFraction('mesh', 'stick'))).toBeGreaterThan(0.01);
  // Thin lines and small spheres cover less than the body does, but they are there.
  expect(stickCoverage).toBeGreaterThan(0.003);
  expect(stickCoverage).toBeLessThan(meshCoverage);
  expect(session.problems.list).toEqual([]);
});

test('a motion still streaming is shown as its frames arrive', async () => {
  const [none, first, beyond, complete] = await session.page.evaluate(() => window.characterHarness!.streaming());
  // Before any frame the dancer stands in its rest pose; then it dances on what has arrived.
  expect(none).toBeGreaterThan(0.02);
  expect(first).toBeGreaterThan(0.03);
  expect(beyond).toBeGreaterThan(0.03); // past the last frame: holds it, no crash
  expect(complete).toBeGreaterThan(0.03);
  expect(session.problems.list).toEqual([]);
});

test('the follow camera tracks a dancer that travels; the orbit camera stays put', async () => {
  const { page } = session;
  // The procedural dance, moved 2 m along +x and 1 m along −z: the camera must come along.
  const moved = proceduralDance({ frames: 100, tempoBpm: 120 });
  const positions = Array.from(moved.positions, (v, i) => (i % 3 === 0 ? v + 2 : i % 3 === 2 ? v - 1 : v));
  await page.evaluate((m) => window.characterHarness!.useMotion(m), {
    fps: moved.fps, positions, skeleton: { ...moved.skeleton, jointNames: [...moved.skeleton.jointNames], parents: [...moved.skeleton.parents], boneChildren: [...moved.skeleton.boneChildren], boneLengthsMetres: [...moved.skeleton.boneLengthsMetres] },
  });
  const orbit = await page.evaluate(() => window.characterHarness!.cameraAfter('orbit', 1, 2));
  const follow = await page.evaluate(() => window.characterHarness!.cameraAfter('follow', 3, 3));
  expect(Math.hypot(follow[0] - 2, follow[2] + 1)).toBeLessThan(0.1);
  expect(follow[1]).toBeGreaterThan(0.9); // about chest height
  expect(follow[1]).toBeLessThan(1.5);
  // Back in orbit mode the centre holds wherever the user left it.
  const still = await page.evaluate(() => window.characterHarness!.cameraAfter('orbit', 4, 2));
  expect(Math.hypot(still[0] - follow[0], still[2] - follow[2])).toBeLessThan(0.01);
  // Orbit did not chase the dancer: its centre stayed where the default dance had been framed.
  expect(Math.hypot(orbit[0] - 2, orbit[2] + 1)).toBeGreaterThan(1);
  expect(session.problems.list).toEqual([]);
});

test('the pose time follows the real AudioContext clock', async () => {
  const { startedAt, pairs } = await session.page.evaluate(() => window.characterHarness!.audioClockTimes());
  const [lastContextTime, lastSongTime] = pairs[pairs.length - 1];
  expect(lastContextTime - startedAt).toBeGreaterThan(0.05); // the hardware clock ran
  for (const [contextTime, songTime] of pairs) expect(songTime).toBeCloseTo(contextTime - startedAt, 9);
  expect(lastSongTime).toBeGreaterThan(0.05);
});
