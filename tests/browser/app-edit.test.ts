// The Choreograph card in headless Chromium, driven with the mouse and the keyboard on
// a user's song: a beat picked on the timeline pauses the view on it and offers poses;
// choosing one changes only the window it is in and the next (the JSON export shows
// it); undo gives back the exact dance; the link and the CLI (from the saved edits
// file) make the same dance; a locked edit survives "New dance".
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { execFile } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { promisify } from 'node:util';
import type { Download, Page } from 'playwright-core';
import { AnimationMixer, Vector3, type Object3D } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { bvhFramePositions, parseBvh } from '../../web/motion/bvh.ts';
import { openPage, repoRoot, startAppServer, type BrowserSession } from '../helpers/browser.ts';
import { WarpGrid } from '../helpers/warp-grid.ts';
import { interactiveNames, timelineSeconds, waitForDance, waitForEngine } from './app-helpers.ts';

const SONG = path.join(repoRoot, 'public/songs/groove-120.mp3');
type Frames = number[][][];

let server: ViteDevServer;
let url: string;
let session: BrowserSession;

beforeAll(async () => {
  ({ server, url } = await startAppServer());
  // The first load transforms every module; on a busy machine that takes over the 30 s default.
  session = await openPage('about:blank');
  await session.page.goto(`${url}?seed=11`, { timeout: 180_000 });
  await waitForEngine(session.page, 300_000);
  await session.page.setInputFiles('#song-input', SONG);
  await waitForDance(session.page, 240_000);
  await session.page.waitForSelector('#beat-next:not([disabled])');
}, 900_000);
afterAll(async () => {
  await session?.close();
  await server?.close();
});

async function download(page: Page, selector: string, timeoutMs = 60_000): Promise<{ name: string; bytes: Buffer; file: string }> {
  const [file] = await Promise.all([page.waitForEvent('download', { timeout: timeoutMs }), page.click(selector)]) as [Download, void];
  const filePath = await file.path();
  return { name: file.suggestedFilename(), bytes: await readFile(filePath), file: filePath };
}

async function exportedFrames(page: Page): Promise<Frames> {
  return (JSON.parse((await download(page, 'button[data-export="json"]')).bytes.toString('utf8')) as { positions: Frames }).positions;
}

/** Frames whose positions differ at all between two exports. */
function changed(a: Frames, b: Frames): number[] {
  return a.flatMap((frame, f) => (JSON.stringify(frame) === JSON.stringify(b[f]) ? [] : [f]));
}

function worstDifference(a: Frames, b: Frames): number {
  let worst = 0;
  a.forEach((frame, f) => frame.forEach((p, j) => p.forEach((v, x) => { worst = Math.max(worst, Math.abs(v - b[f][j][x])); })));
  return worst;
}

/** Waits for the editor's "Regenerated … in N ms" line after an action. */
async function edited(page: Page, action: () => Promise<void>): Promise<string> {
  await page.evaluate(() => { document.getElementById('editor-live')!.textContent = ''; });
  await action();
  await page.waitForFunction(() => /in \d+ ms\.$/.test(document.getElementById('editor-live')?.textContent ?? ''), undefined, { timeout: 60_000 });
  await page.waitForSelector('.pose-choice:not([disabled])');
  return (await page.textContent('#editor-live')) ?? '';
}

/** The selected beat's number and its time from the status line. */
async function selectedBeat(page: Page): Promise<number> {
  const text = (await page.textContent('#editor-status')) ?? '';
  const m = /^Beat (\d+) of (\d+)/.exec(text);
  if (!m) throw new Error(`no beat selected: "${text}"`);
  return Number(m[1]);
}

/** The BVH, 2D keypoint and GLB exports of the dance the page shows now. */
async function otherExports(page: Page): Promise<{ bvh: ReturnType<typeof parseBvh>; keypoints: number[][]; glbHips: (t: number) => Vector3 }> {
  const bvh = parseBvh((await download(page, 'button[data-export="bvh"]')).bytes.toString('utf8'));
  const openpose = JSON.parse((await download(page, 'button[data-export="keypoints"]')).bytes.toString('utf8')) as { frames: Array<{ people: Array<{ pose_keypoints_2d: number[] }> }> };
  const bytes = (await download(page, 'button[data-export="glb"]', 180_000)).bytes;
  const gltf = await new GLTFLoader().parseAsync(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer, '');
  const hips = gltf.scene.getObjectByProperty('type', 'Bone') as Object3D;
  const mixer = new AnimationMixer(gltf.scene);
  mixer.clipAction(gltf.animations[0]).play();
  return {
    bvh,
    keypoints: openpose.frames.map((f) => f.people[0].pose_keypoints_2d),
    glbHips: (t) => {
      mixer.setTime(t);
      gltf.scene.updateMatrixWorld(true);
      return hips.getWorldPosition(new Vector3());
    },
  };
}

/** Largest |difference| between two joints' lists of positions (or two keypoint rows). */
const largestGap = (a: ArrayLike<number>, b: ArrayLike<number>): number => Math.max(...Array.from(a, (v, i) => Math.abs(v - b[i])));

let before: Frames;
let after: Frames;

describe('choreographing a dance beat by beat', () => {
  test('a click on a beat mark selects it, pauses there and offers the poses as pictures of the character', async () => {
    const { page } = session;
    before = await exportedFrames(page);
    await page.click('#play-button');
    await page.waitForFunction(() => Number(document.querySelector('.timeline')?.getAttribute('aria-valuenow')) > 0.5);
    // Beat at 12.0 s (groove-120 beats every 0.5 s from 0): its mark on the timeline.
    const box = (await page.locator('.timeline').boundingBox())!;
    const duration = before.length / 10;
    await page.mouse.click(box.x + (12 / duration) * box.width, box.y + box.height / 2);
    await page.waitForSelector('.pose-choice:not([disabled])', { timeout: 60_000 });
    expect(await page.getAttribute('#play-button', 'aria-pressed')).toBe('false');
    expect(await timelineSeconds(page)).toBeCloseTo(12, 1);
    expect(await page.textContent('#editor-status')).toMatch(/^Beat \d+ of \d+, at 0:12/);
    // Generated, four other draws, the mirror: each a picture with the dancer in it.
    const tiles = await page.$$eval('.pose-choice:not([hidden])', (buttons) => buttons.map((b) => {
      const c = b.querySelector('canvas')!;
      const px = c.getContext('2d')!.getImageData(0, 0, c.width, c.height).data;
      const seen = new Set<number>();
      for (let i = 0; i < px.length; i += 4) seen.add((px[i] >> 4) * 256 + (px[i + 1] >> 4) * 16 + (px[i + 2] >> 4));
      return { name: b.getAttribute('aria-label'), pressed: b.getAttribute('aria-pressed'), colours: seen.size, data: c.toDataURL() };
    }));
    expect(tiles.map((t) => t.name)).toEqual(['Generated pose', 'Another draw 1', 'Another draw 2', 'Another draw 3', 'Another draw 4', 'Mirrored pose']);
    expect(tiles.map((t) => t.pressed)).toEqual(['true', 'false', 'false', 'false', 'false', 'false']);
    for (const t of tiles) expect(t.colours, t.name ?? '').toBeGreaterThan(8);
    expect(new Set(tiles.map((t) => t.data)).size).toBe(6);
  }, 120_000);

  test('choosing another pose rewrites only its window and the next; undo and redo with the keyboard are exact', async () => {
    const { page } = session;
    const line = await edited(page, () => page.click('button[aria-label="Another draw 2"]'));
    expect(await page.getAttribute('button[aria-label="Another draw 2"]', 'aria-pressed')).toBe('true');
    after = await exportedFrames(page);
    const diff = changed(before, after);
    // 12.0 s = frame 120, window 2 (keeps frames 120–169); the re-seeded window 3 keeps 170–219
    // (of the tempo-warped grid when the spec has one: tests/helpers/warp-grid.ts).
    const json = JSON.parse((await download(page, 'button[data-export="json"]')).bytes.toString('utf8')) as { beats: number[]; positions: Frames };
    const [from, to] = new WarpGrid(json.beats, json.positions.length).editSpan(120);
    // The line names the seconds regenerated: those two windows (10 s on the song's grid).
    const seconds = Number(/^Another draw 2\. Regenerated (\d+) s of the dance in \d+ ms\.$/.exec(line)?.[1]);
    expect(Math.abs(seconds - (to - from) / 10)).toBeLessThanOrEqual(1);
    expect(diff.length).toBeGreaterThan(10);
    expect(Math.min(...diff)).toBeGreaterThanOrEqual(from);
    expect(Math.max(...diff)).toBeLessThan(to);
    expect(new URL(page.url()).searchParams.get('edits')).toMatch(/^120d\d+$/);
    await page.locator('body').press('Control+z');
    await page.waitForFunction(() => /^Undone\./.test(document.getElementById('editor-live')?.textContent ?? ''), undefined, { timeout: 60_000 });
    expect(changed(before, await exportedFrames(page))).toEqual([]);
    expect(new URL(page.url()).searchParams.get('edits')).toBeNull();
    await page.locator('body').press('Control+Shift+Z');
    await page.waitForFunction(() => /^Redone\./.test(document.getElementById('editor-live')?.textContent ?? ''), undefined, { timeout: 60_000 });
    expect(changed(after, await exportedFrames(page))).toEqual([]);
  }, 240_000);

  test('every export carries the edit: BVH, 2D keypoints and GLB change inside the edited windows, not before them', async () => {
    const { page } = session;
    // The orbit camera stays put; the follow camera would move with the edited dancer.
    await page.check('input[name="camera"][value="orbit"]', { force: true });
    await page.waitForTimeout(1500);
    const now = await otherExports(page); // the edit of the test before is in place
    await page.locator('body').press('Control+z');
    await page.waitForFunction(() => /^Undone\./.test(document.getElementById('editor-live')?.textContent ?? ''), undefined, { timeout: 60_000 });
    const unedited = await otherExports(page);
    await page.locator('body').press('Control+Shift+Z');
    await page.waitForFunction(() => /^Redone\./.test(document.getElementById('editor-live')?.textContent ?? ''), undefined, { timeout: 60_000 });
    expect(changed(after, await exportedFrames(page))).toEqual([]);
    // The edit moved the body inside frames 120–219 (12–22 s) and nowhere before.
    const inside = [130, 150, 180, 200];
    const flat = (frames: Frames, f: number): number[] => frames[f].flat();
    expect(Math.max(...inside.map((f) => largestGap(flat(before, f), flat(after, f))))).toBeGreaterThan(0.02);
    // BVH: each frame's joints, by its own forward kinematics, are where the edited JSON says.
    const joints = JSON.parse((await download(page, 'button[data-export="json"]')).bytes.toString('utf8')) as { joints: string[] };
    const bvhAt = (clip: ReturnType<typeof parseBvh>, f: number): number[] => {
      const world = bvhFramePositions(clip, f);
      return joints.joints.flatMap((name) => {
        const k = clip.joints.findIndex((j) => j.name === name);
        return k === clip.joints.findIndex((j) => j.parent < 0) ? world[k].position : world[k].tail;
      });
    };
    for (const f of [50, ...inside]) expect(largestGap(bvhAt(now.bvh, f), flat(after, f)), `BVH frame ${f}`).toBeLessThan(0.01);
    for (const f of inside) expect(largestGap(bvhAt(unedited.bvh, f), flat(before, f)), `unedited BVH frame ${f}`).toBeLessThan(0.01);
    // 2D keypoints (30 fps): identical before 12 s, different inside the edit.
    expect(largestGap(now.keypoints[150], unedited.keypoints[150])).toBe(0);
    expect(Math.max(...inside.map((f) => largestGap(now.keypoints[3 * f], unedited.keypoints[3 * f])))).toBeGreaterThan(2);
    // GLB: the character's hips follow the edited dance (its clip is sampled at 30 fps).
    expect(now.glbHips(5).distanceTo(unedited.glbHips(5))).toBeLessThan(1e-4);
    expect(Math.max(...inside.map((f) => now.glbHips(f / 10).distanceTo(unedited.glbHips(f / 10))))).toBeGreaterThan(0.01);
    await page.check('input[name="camera"][value="follow"]', { force: true });
  }, 480_000);

  test('"," and "." step beat by beat, and a pose is chosen from the keyboard', async () => {
    const { page } = session;
    await page.locator('body').focus();
    const first = await selectedBeat(page);
    await page.keyboard.press('.');
    await page.waitForFunction((n) => (document.getElementById('editor-status')?.textContent ?? '').startsWith(`Beat ${n + 1} `), first);
    await page.keyboard.press(',');
    await page.keyboard.press('.');
    await page.keyboard.press('.');
    await page.waitForFunction((n) => (document.getElementById('editor-status')?.textContent ?? '').startsWith(`Beat ${n + 2} `), first);
    await page.waitForSelector('.pose-choice:not([disabled])');
    await page.focus('button[aria-label="Mirrored pose"]');
    await edited(page, () => page.keyboard.press('Enter'));
    expect(await page.getAttribute('button[aria-label="Mirrored pose"]', 'aria-pressed')).toBe('true');
    expect(new URL(page.url()).searchParams.get('edits')).toMatch(/^120d\d+\.130m$/);
  }, 120_000);

  test('the new controls are named and reachable with Tab', async () => {
    const { page } = session;
    const names = (await interactiveNames(page)).map((c) => c.name);
    for (const wanted of ['Previous beat', 'Next beat', 'Generated pose', 'Another draw 1', 'Another draw 4', 'Mirrored pose', "Keep this beat's pose on New dance", 'Undo', 'Redo', 'Save edits']) {
      expect(names, wanted).toContain(wanted);
    }
    await page.focus('#beat-prev');
    const reached = new Set<string>();
    for (let i = 0; i < 14; i++) {
      reached.add(await page.evaluate(() => (document.activeElement as HTMLElement).getAttribute('aria-label') ?? document.activeElement!.id));
      await page.keyboard.press('Tab');
    }
    for (const id of ['beat-prev', 'beat-next', 'Generated pose', 'Another draw 3', 'Mirrored pose', 'edit-lock', 'edit-undo', 'edits-save']) expect([...reached], id).toContain(id);
  });

  test('the link on the same song and the CLI with the saved edits file make the same dance', async () => {
    const { page } = session;
    const edited = await exportedFrames(page);
    const saved = await download(page, '#edits-save');
    expect(saved.name).toBe('groove-120-dance-11-edits.json');
    // The link, opened in another tab with the same song file.
    const other = await session.context.newPage();
    try {
      await other.goto(page.url(), { timeout: 180_000 });
      await waitForEngine(other, 300_000);
      await other.setInputFiles('#song-input', SONG);
      await waitForDance(other, 240_000);
      await other.waitForSelector('#beat-next:not([disabled])');
      expect(worstDifference(edited, await exportedFrames(other))).toBeLessThanOrEqual(1e-5);
    } finally {
      await other.close();
    }
    // The CLI under Node, from the file the app saved.
    const dir = mkdtempSync(path.join(tmpdir(), 'app-edit-'));
    await promisify(execFile)(path.join(repoRoot, 'node_modules/.bin/tsx'), [
      path.join(repoRoot, 'web/cli/dance.ts'), SONG, '--seed', '11', '--edits', saved.file, '--out', path.join(dir, 'cli.json'),
    ], { cwd: repoRoot });
    const cli = (JSON.parse(readFileSync(path.join(dir, 'cli.json'), 'utf8')) as { positions: Frames }).positions;
    expect(cli).toHaveLength(edited.length);
    expect(worstDifference(edited, cli)).toBeLessThanOrEqual(1e-3);
  }, 600_000);

  test('a locked edit keeps its pose through "New dance"; the rest changes', async () => {
    const { page } = session;
    const old = await exportedFrames(page);
    await edited(page, () => page.check('#edit-lock'));
    expect(new URL(page.url()).searchParams.get('edits')).toMatch(/\.130Lm$/);
    await page.click('#new-dance');
    await page.waitForFunction(() => (document.querySelector('button[data-export="bvh"]') as HTMLButtonElement).disabled);
    await waitForDance(page);
    await page.waitForSelector('#beat-next:not([disabled])');
    const next = await exportedFrames(page);
    const edits = new URL(page.url()).searchParams.get('edits') ?? '';
    expect(edits).toMatch(/^130Lp[A-Za-z0-9_-]+$/); // only the locked one, as the pose it held
    // The body's shape at the beat (positions relative to the root) stays; elsewhere it differs.
    // RPS passes its key poses through closely, not exactly: with the livelier cpu-lively
    // set the locked frame's largest coordinate differs by 0.09–0.11 m between the two
    // dances, while frames away from it differ by up to 0.47–0.81 m (measured 2026-12-17).
    const shape = (frames: Frames, f: number): number[] => frames[f].flatMap((p) => p.map((v, a) => v - frames[f][2][a]));
    const gap = (a: number[], b: number[]): number => Math.max(...a.map((v, i) => Math.abs(v - b[i])));
    expect(gap(shape(old, 130), shape(next, 130))).toBeLessThan(0.15);
    // Away from it (frames outside windows 2 and 3) the new seed's dance is another one.
    expect(Math.max(...[40, 70, 100, 250, 280].map((f) => gap(shape(old, f), shape(next, f))))).toBeGreaterThan(0.25);
    expect(session.problems.list).toEqual([]);
  }, 300_000);
});
