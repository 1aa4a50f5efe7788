// End to end on the demo song, in headless Chromium with the real modules: a user's file
// goes through decoding, analysis and generation with no network request; playback
// drives the pose from the audio clock; every export writes a file that parses back.
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import type { Download, Page } from 'playwright-core';
import { AnimationMixer, Vector3, type Object3D } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { openPage, repoRoot, startAppServer, type BrowserSession } from '../helpers/browser.ts';
import { bvhFramePositions, parseBvh } from '../../web/motion/bvh.ts';
import {
  imageDifference, interactiveNames, settledViewportShot, timelineSeconds, viewportShotsWhilePlaying, waitForDance, waitForEngine,
} from './app-helpers.ts';

const DEMO_SONG = path.join(repoRoot, 'public/songs/groove-120.mp3');

let server: ViteDevServer;
let url: string;
let session: BrowserSession;
/** Requests the page made while it processed the user's song. */
let requestsWhileProcessing: string[] = [];
let playableBeforeComplete = false;

beforeAll(async () => {
  ({ server, url } = await startAppServer());
  session = await openPage(url, { extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
  const { page } = session;
  await waitForEngine(page);
  await page.waitForLoadState('networkidle');
  // From here on, processing a song of the user's own must not touch the network.
  const requests: string[] = [];
  const record = (request: { url(): string }): void => { requests.push(request.url()); };
  page.on('request', record);
  await page.evaluate(() => {
    // Notes when Play becomes possible and when the exports (whole dance) do.
    const log: string[] = [];
    (window as unknown as { __danceLog: string[] }).__danceLog = log;
    const play = document.getElementById('play-button') as HTMLButtonElement;
    const bvh = document.querySelector('button[data-export="bvh"]') as HTMLButtonElement;
    new MutationObserver(() => {
      if (!play.disabled && !log.includes('playable')) log.push('playable');
      if (!bvh.disabled && !log.includes('complete')) log.push('complete');
    }).observe(document.body, { attributes: true, subtree: true, attributeFilter: ['disabled'] });
  });
  await page.setInputFiles('#song-input', DEMO_SONG);
  await page.waitForSelector('#progress-card:not([hidden])');
  await waitForDance(page);
  page.off('request', record);
  requestsWhileProcessing = requests;
  const log = await page.evaluate(() => (window as unknown as { __danceLog: string[] }).__danceLog);
  playableBeforeComplete = log.indexOf('playable') >= 0 && log.indexOf('playable') < log.indexOf('complete');
}, 240_000);

afterAll(async () => {
  await session?.close();
  await server?.close();
});

async function download(page: Page, selector: string, timeoutMs = 60_000): Promise<{ name: string; bytes: Buffer }> {
  const [file] = await Promise.all([page.waitForEvent('download', { timeout: timeoutMs }), page.click(selector)]) as [Download, void];
  const filePath = await file.path();
  return { name: file.suggestedFilename(), bytes: await readFile(filePath) };
}

describe('a song of the user\'s own, start to finish', () => {
  test('processing it made no network request at all', () => {
    expect(requestsWhileProcessing).toEqual([]);
  });

  test('the song facts, the seed in the URL and the backend are shown', async () => {
    const { page } = session;
    expect(await page.textContent('#song-title')).toBe('groove-120.mp3');
    expect(await page.textContent('#fact-tempo')).toMatch(/^1(19|20|21) BPM$/);
    expect(Number(await page.textContent('#fact-beats'))).toBeGreaterThan(50);
    const seed = await page.textContent('#seed-value');
    expect(new URL(page.url()).searchParams.get('seed')).toBe(seed);
    expect(new URL(page.url()).searchParams.get('song')).toBeNull();
    expect(session.problems.list).toEqual([]);
  });

  test('the dance became playable before the whole song was generated', () => {
    expect(playableBeforeComplete).toBe(true);
  });

  test('the Play button was painted before the dance\'s first 3D frame was drawn (that draw would hold it back)', async () => {
    const { page } = session;
    const marks = await page.evaluate(() => Object.fromEntries(['song:first-window', 'song:play-shown', 'song:first-dance-frame']
      .map((name) => [name, performance.getEntriesByName(`daw:${name}`)[0]?.startTime ?? null])));
    expect(marks['song:first-window']).not.toBeNull();
    expect(marks['song:play-shown']).not.toBeNull();
    expect(marks['song:first-dance-frame']).not.toBeNull();
    expect(marks['song:play-shown']!).toBeGreaterThanOrEqual(marks['song:first-window']!);
    expect(marks['song:first-dance-frame']!).toBeGreaterThan(marks['song:play-shown']!);
  });

  test('the pose follows the audio clock: it moves while playing, and a time always shows the same pose', async () => {
    const { page } = session;
    const seconds = (): Promise<number> => timelineSeconds(page);
    await page.click('#play-button');
    expect(await page.getAttribute('#play-button', 'aria-pressed')).toBe('true');
    // Moving: 3 s of song later (timed by the song's clock) the picture has left the first
    // shot's. Not one second: a dancer may move little in one, and a loaded machine drops
    // frames; two shots, not four: at load 7 each takes seconds of a 30 s song. The exact
    // pose-per-time is checked by seeking below.
    const shots = await viewportShotsWhilePlaying(page, 1.5, 3, 2);
    // Pause at once: the song is 30 s, and on a loaded machine the comparisons below take
    // long enough for it to end (Space on an ended song plays it again).
    await page.keyboard.press('Space');
    expect(await page.getAttribute('#play-button', 'aria-pressed'), `paused at ${await seconds()} s of 30.5`).toBe('false');
    expect(shots[1].seconds - shots[0].seconds).toBeGreaterThanOrEqual(3);
    const moved = await Promise.all(shots.slice(1).map(({ shot }) => imageDifference(page, shots[0].shot, shot)));
    expect(Math.max(...moved), `picture change from ${shots[0].seconds} s, per later shot: ${moved.join(', ')}`).toBeGreaterThan(0.002);
    await settledViewportShot(page);
    const pausedAt = await seconds();
    expect(pausedAt).toBeGreaterThanOrEqual(shots[1].seconds);
    // Paused, the clock stands still.
    await settledViewportShot(page);
    expect(await seconds()).toBe(pausedAt);
    const seekTo = async (key: 'ArrowRight' | 'ArrowLeft', expected: number): Promise<Buffer> => {
      await page.keyboard.press(key);
      await page.waitForFunction((t) => Math.abs(Number(document.querySelector('.timeline')?.getAttribute('aria-valuenow')) - t) < 0.01, expected);
      return settledViewportShot(page);
    };
    // Seeking: a different time shows a different pose; the same time, the same pose.
    // (Played through, feet stay planted where they landed; a seek starts them afresh.)
    const later = await seekTo('ArrowRight', pausedAt + 5);
    const back = await seekTo('ArrowLeft', pausedAt);
    expect(await imageDifference(page, later, back)).toBeGreaterThan(0.002);
    await seekTo('ArrowRight', pausedAt + 5);
    const backAgain = await seekTo('ArrowLeft', pausedAt);
    expect(await imageDifference(page, back, backAgain)).toBeLessThan(0.001);
  });

  test('every control is labelled and reachable with Tab', async () => {
    const { page } = session;
    const unnamed = (await interactiveNames(page)).filter((c) => c.name === '');
    expect(unnamed).toEqual([]);
    const wanted = ['help-button', 'play-button', 'timeline', 'change-song', 'new-dance', 'copy-link', 'beat-prev', 'beat-next', 'character', 'pick-rig', 'camera', 'video-length', 'export-bvh', 'export-glb', 'export-json', 'export-keypoints', 'export-video'];
    await page.evaluate(() => (document.activeElement as HTMLElement | null)?.blur());
    const reached = new Set<string>();
    for (let i = 0; i < 40; i++) {
      await page.keyboard.press('Tab');
      const id = await page.evaluate(() => {
        const el = document.activeElement as HTMLElement | null;
        if (!el) return '';
        if (el.classList.contains('timeline')) return 'timeline';
        if (el instanceof HTMLInputElement && el.type === 'radio') return el.name;
        if (el.dataset.export) return `export-${el.dataset.export}`;
        return el.id;
      });
      reached.add(id);
    }
    expect(wanted.filter((w) => !reached.has(w))).toEqual([]);
  });

  test('BVH and JSON exports read back, and agree on where every joint is', async () => {
    const bvhFile = await download(session.page, 'button[data-export="bvh"]');
    expect(bvhFile.name).toMatch(/^groove-120-dance-\d+\.bvh$/);
    const clip = parseBvh(bvhFile.bytes.toString('utf8'));
    expect(clip.frameTimeSeconds).toBeCloseTo(0.1, 6);
    expect(clip.frames.length).toBeGreaterThan(290);

    const jsonFile = await download(session.page, 'button[data-export="json"]');
    const data = JSON.parse(jsonFile.bytes.toString('utf8')) as Record<string, unknown>;
    expect(data.fps).toBe(10);
    const joints = data.joints as string[];
    expect(joints).toHaveLength(23);
    expect(joints).toContain('left_knee');
    expect((data.parents as number[]).filter((p) => p === -1)).toHaveLength(1);
    const positions = data.positions as number[][][];
    expect(positions).toHaveLength(clip.frames.length);
    expect(positions[100]).toHaveLength(23);
    expect(positions[100].every((p) => p.length === 3 && p.every(Number.isFinite))).toBe(true);
    expect((data.beats as number[]).length).toBeGreaterThan(50);

    // The BVH's forward kinematics puts each named joint where the JSON says (1 cm).
    const frame = 150;
    const bvhJoints = bvhFramePositions(clip, frame);
    let compared = 0;
    clip.joints.forEach((joint, k) => {
      const j = joints.indexOf(joint.name);
      if (j < 0) return;
      const [x, y, z] = positions[frame][j];
      // The root is its joint; every other BVH joint's segment ends at its namesake.
      const p = joint.parent < 0 ? bvhJoints[k].position : bvhJoints[k].tail;
      expect(Math.hypot(p[0] - x, p[1] - y, p[2] - z)).toBeLessThan(0.01);
      compared++;
    });
    expect(compared).toBe(23);
  });

  test('2D keypoints export is OpenPose COCO-18 JSON at 30 fps', async () => {
    const { name, bytes } = await download(session.page, 'button[data-export="keypoints"]');
    expect(name).toMatch(/-openpose\.json$/);
    const data = JSON.parse(bytes.toString('utf8')) as {
      format: string; fps: number; keypointNames: string[]; widthPx: number; heightPx: number;
      frames: Array<{ people: Array<{ pose_keypoints_2d: number[] }> }>;
    };
    expect(data.format).toBe('openpose-coco18');
    expect(data.keypointNames).toHaveLength(18);
    expect(data.fps).toBe(30);
    expect(data.frames.length).toBeGreaterThan(850);
    const kp = data.frames[200].people[0].pose_keypoints_2d;
    expect(kp).toHaveLength(54);
    // The neck and both hips are in the picture.
    for (const slot of [1, 8, 11]) {
      expect(kp[slot * 3 + 2]).toBe(1);
      expect(kp[slot * 3]).toBeGreaterThan(0);
      expect(kp[slot * 3]).toBeLessThan(data.widthPx);
      expect(kp[slot * 3 + 1]).toBeLessThan(data.heightPx);
    }
  });

  test('GLB export loads back with GLTFLoader: a skinned character with the dance as its animation', async () => {
    const { bytes } = await download(session.page, 'button[data-export="glb"]', 120_000);
    const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
    const gltf = await new GLTFLoader().parseAsync(buffer as ArrayBuffer, '');
    expect(gltf.animations).toHaveLength(1);
    const clip = gltf.animations[0];
    expect(clip.duration).toBeGreaterThan(29);
    expect(clip.tracks.some((t) => t.name.endsWith('.quaternion'))).toBe(true);
    expect(clip.tracks.length).toBeGreaterThan(10);
    let skinned = 0;
    gltf.scene.traverse((node) => { if ((node as { isSkinnedMesh?: boolean }).isSkinnedMesh) skinned++; });
    expect(skinned).toBeGreaterThan(0);
    // Played back, the hips travel as the app's own joint positions say (JSON export).
    const hips = gltf.scene.getObjectByProperty('type', 'Bone') as Object3D;
    expect(hips.name).toMatch(/Hips$/);
    const mixer = new AnimationMixer(gltf.scene);
    mixer.clipAction(clip).play();
    const glbHips = (t: number): Vector3 => {
      mixer.setTime(t);
      gltf.scene.updateMatrixWorld(true);
      return hips.getWorldPosition(new Vector3());
    };
    const json = JSON.parse((await download(session.page, 'button[data-export="json"]')).bytes.toString('utf8')) as { joints: string[]; positions: number[][][] };
    const midHips = (t: number): Vector3 => {
      const frame = json.positions[Math.round(t * 10)];
      const [l, r] = [json.joints.indexOf('left_hip'), json.joints.indexOf('right_hip')];
      return new Vector3(...frame[l]).add(new Vector3(...frame[r])).multiplyScalar(0.5);
    };
    for (const [t1, t2] of [[2, 12], [5, 25]]) {
      const travelled = glbHips(t2).sub(glbHips(t1));
      const expected = midHips(t2).sub(midHips(t1));
      // The default dancer is built to the motion's size (scale 1); hips bone vs mid-hips
      // differ by a few centimetres that turn with the pelvis: across the floor they
      // travel alike (Node, 40 random seeds of this song: at most 2.2 cm apart).
      expect(Math.hypot(travelled.x - expected.x, travelled.z - expected.z)).toBeLessThan(0.06);
      // Up and down the rig is put on the floor by its soles (SoleGrounding): its legs
      // keep their lengths where the network's joints do not, so its hips may rise or
      // sink against the joints' (same 40 seeds: up to 21 cm). Bounded, not equal.
      expect(Math.abs(travelled.y - expected.y)).toBeLessThan(0.35);
    }
    expect(glbHips(3).distanceTo(glbHips(4))).toBeGreaterThan(0);
  }, 120_000);

  test('video export records WebM with a picture and the song\'s sound', async () => {
    const { page } = session;
    // The video starts at the playhead: from the song's start, whatever the tests before left.
    await page.focus('#play-button');
    await page.keyboard.press('Home');
    await page.waitForFunction(() => Number(document.querySelector('.timeline')?.getAttribute('aria-valuenow')) === 0);
    await page.selectOption('#video-length', '5');
    const { name, bytes } = await download(page, 'button[data-export="video"]', 60_000);
    expect(name).toMatch(/\.webm$/);
    expect(bytes.subarray(0, 4).toString('hex')).toBe('1a45dfa3'); // EBML magic
    const text = bytes.toString('latin1');
    expect(text).toMatch(/V_VP[89]/);
    expect(text).toContain('A_OPUS');
    expect(bytes.length).toBeGreaterThan(20_000);
  });

  test('"New dance" makes a new seed, puts it in the URL, and changes the dance; the link reproduces it', async () => {
    const { page } = session;
    const atTenSeconds = async (p: Page): Promise<Buffer> => {
      await p.focus('#play-button'); // page shortcuts, not a focused select's own keys
      await p.keyboard.press('Home');
      await p.keyboard.press('ArrowRight');
      await p.keyboard.press('ArrowRight');
      await p.waitForFunction(() => Number(document.querySelector('.timeline')?.getAttribute('aria-valuenow')) === 10);
      return settledViewportShot(p);
    };
    const before = await atTenSeconds(page);
    const oldSeed = await page.textContent('#seed-value');
    await page.click('#new-dance');
    await waitForDance(page);
    const newSeed = await page.textContent('#seed-value');
    expect(newSeed).not.toBe(oldSeed);
    expect(new URL(page.url()).searchParams.get('seed')).toBe(newSeed);
    const after = await atTenSeconds(page);
    expect(await imageDifference(page, before, after)).toBeGreaterThan(0.002);
    expect(session.problems.list).toEqual([]);

    // Whoever opens the link with the same song sees the same dance.
    const shared = await session.context.newPage();
    try {
      await shared.goto(page.url());
      await waitForEngine(shared);
      await shared.setInputFiles('#song-input', DEMO_SONG);
      await waitForDance(shared);
      expect(await shared.textContent('#seed-value')).toBe(newSeed);
      expect(await imageDifference(shared, await atTenSeconds(shared), after)).toBeLessThan(0.001);
    } finally {
      await shared.close();
    }
  }, 300_000);
});
