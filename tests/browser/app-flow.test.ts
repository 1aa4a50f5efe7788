// The app's flows around a dance: the demo song from the button and from a shared link,
// cancelling, a new song replacing one in progress, a user's rig, and view switches.
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { openPage, repoRoot, startAppServer, type BrowserSession } from '../helpers/browser.ts';
import { imageDifference, settledViewportShot, waitForDance, waitForEngine } from './app-helpers.ts';

const SONGS = path.join(repoRoot, 'public/songs');

let server: ViteDevServer;
let url: string;
let session: BrowserSession;

beforeAll(async () => {
  ({ server, url } = await startAppServer());
  session = await openPage(url);
  await waitForEngine(session.page);
}, 180_000);
afterAll(async () => {
  await session?.close();
  await server?.close();
});

describe('around a dance', () => {
  test('Cancel during the work returns to the start screen', async () => {
    const { page } = session;
    await page.click('#demo-song');
    await page.waitForSelector('#progress-card:not([hidden])');
    expect(new URL(page.url()).searchParams.get('song')).toBe('demo');
    await page.click('#cancel-button');
    await page.waitForSelector('#empty-state:not([hidden])');
    expect(await page.isHidden('#progress-card')).toBe(true);
    expect(await page.textContent('#export-status')).toContain('Cancelled');
    expect(await page.isDisabled('#play-button')).toBe(true);
    expect(await page.textContent('#song-title')).toBe('No song yet');
    expect(session.problems.list).toEqual([]);
  });

  test('a new song while one is in progress replaces it cleanly', async () => {
    const { page } = session;
    await page.click('#demo-song');
    await page.waitForSelector('#progress-card:not([hidden])');
    await page.setInputFiles('#song-input', path.join(SONGS, 'tempo-jump.mp3'));
    await waitForDance(page);
    expect(await page.textContent('#song-title')).toBe('tempo-jump.mp3');
    expect(new URL(page.url()).searchParams.get('song')).toBeNull();
    // tempo-jump.beats.json: the beats of the song that won, not of the demo (60 beats).
    const truth = JSON.parse(await readFile(path.join(SONGS, 'tempo-jump.beats.json'), 'utf8')) as { beatTimesSeconds: number[] };
    expect(Math.abs(Number(await page.textContent('#fact-beats')) - truth.beatTimesSeconds.length)).toBeLessThanOrEqual(1);
    expect(await page.textContent('#fact-tempo')).not.toBe('120 BPM');
    expect(await page.isHidden('#progress-card')).toBe(true);
    expect(await page.isHidden('#alert')).toBe(true);
    expect(session.problems.list).toEqual([]);
  });

  test('the stick figure and the camera modes switch the view; F toggles the camera', async () => {
    const { page } = session;
    await page.focus('#play-button');
    await page.keyboard.press('ArrowRight');
    const dancer = await settledViewportShot(page);
    await page.check('input[name="character"][value="stick"]');
    const stick = await settledViewportShot(page);
    expect(await imageDifference(page, dancer, stick)).toBeGreaterThan(0.005);
    await page.check('input[name="character"][value="default"]');
    await page.focus('#play-button');
    await page.keyboard.press('f');
    expect(await page.isChecked('input[name="camera"][value="orbit"]')).toBe(true);
    await page.keyboard.press('f');
    expect(await page.isChecked('input[name="camera"][value="follow"]')).toBe(true);
  });

  test('a rig the user brings dances, and a file that is not a rig gets a plain message', async () => {
    const { page } = session;
    // Our own GLB export is a Mixamo-named skinned character: bring it back as a user rig.
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('button[data-export="glb"]')]);
    const glb = await readFile(await download.path());
    const before = await settledViewportShot(page);
    await page.setInputFiles('#rig-input', { name: 'my-dancer.glb', mimeType: 'model/gltf-binary', buffer: glb });
    await page.waitForFunction(() => (document.querySelector('input[name="character"][value="rig"]') as HTMLInputElement).checked);
    expect(await page.isEnabled('input[name="character"][value="rig"]')).toBe(true);
    expect(await page.textContent('#export-status')).toContain('is dancing');
    expect(await page.isHidden('#alert')).toBe(true);
    // It is the default dancer's own mesh and bones, so it dances just as the default one.
    const withRig = await settledViewportShot(page);
    expect(await imageDifference(page, before, withRig)).toBeLessThan(0.05);
    await page.setInputFiles('#rig-input', { name: 'notes.glb', mimeType: 'model/gltf-binary', buffer: Buffer.from('this is not a model') });
    await page.waitForSelector('#alert:not([hidden])');
    expect(await page.textContent('#alert p')).toMatch(/notes\.glb/);
    // The rig that worked is still the one shown.
    expect(await page.isChecked('input[name="character"][value="rig"]')).toBe(true);
    await page.click('#alert button');
    expect(session.problems.list).toEqual([]);
  });

  test('a shared demo link (?song=demo&seed=N) loads the demo song with that seed', async () => {
    const shared = await session.context.newPage();
    try {
      await shared.goto(`${url}?song=demo&seed=4242`);
      await waitForDance(shared);
      expect(await shared.textContent('#seed-value')).toBe('4242');
      expect(await shared.textContent('#song-title')).toMatch(/groove-120/);
      expect(new URL(shared.url()).searchParams.get('seed')).toBe('4242');
      expect(new URL(shared.url()).searchParams.get('song')).toBe('demo');
    } finally {
      await shared.close();
    }
  }, 180_000);
});
