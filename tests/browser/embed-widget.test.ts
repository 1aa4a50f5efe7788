// <dance-anyway> from the library build, on a static page served without Vite and under
// the app's strict CSP (tests/helpers/csp-server.ts): two widgets share one model runtime and both dance; the page's styles
// are untouched, and a hostile page style does not reach inside the widget; a missing or
// damaged song, or missing models, give an error event that says what to do.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { mkdtemp, rm, writeFile, mkdir, symlink } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { build } from 'vite';
import type { BrowserContext, Page } from 'playwright-core';
import { launchChromium, repoRoot, watchPage, type PageProblems } from '../helpers/browser.ts';
import { encodeMp3, longSong, renderSong } from '../../scripts/songs/index.ts';
import { serveWithCsp, type CspServer } from '../helpers/csp-server.ts';
import { SOFTWARE_RENDER_SCALE } from '../../web/render/stage.ts';
import { DAMAGED, MPEG_FRAME_HEADER, headerThenNoise } from '../helpers/bad-inputs.ts';
import { largestJointMoveMetres, pageStyleSnapshot, shadowStyleSnapshot, waitForWidgetPose, type WidgetPose } from './embed-page-probes.ts';
import { analyzeFile } from '../../web/audio/analyze-file.ts';

let workDir = '';
/** A beat of song-edit.mp3 in generation window 0 (frames 20–69), the one its widget edits. */
let editedBeatFrame = 0;
let server: CspServer;
let browser: Awaited<ReturnType<typeof launchChromium>>;

const PAGE_CSS = `
body { margin: 24px; font: 16px/1.5 Georgia, serif; color: rgb(20, 40, 60); background: rgb(250, 248, 240); }
h1 { font-size: 28px; margin: 0 0 12px; }
p.lead { color: rgb(90, 30, 30); padding: 4px; }
button.page-button { font: 13px Verdana, sans-serif; padding: 6px 10px; border: 2px solid rgb(0, 90, 0); }
dance-anyway { display: block; width: 320px; height: 240px; margin: 8px 0; }
`;
/** A page that styles everything it can reach: none of it may show inside the widget. */
const HOSTILE_CSS = `* { color: red !important; border: 5px solid blue !important; font-family: 'Comic Sans MS', cursive !important; padding: 9px !important; background: yellow !important; }`;

function pageHtml(options: { script: boolean; css: string[]; widgets: string }): string {
  return [
    '<!doctype html><html lang="en"><head><meta charset="utf-8"><title>embed test</title><link rel="icon" href="data:,">',
    ...options.css.map((href) => `<link rel="stylesheet" href="${href}">`),
    '</head><body>',
    '<h1>A page about dancing</h1><p class="lead">Some text of the page itself.</p>',
    '<button class="page-button" type="button">A page button</button>',
    options.widgets,
    '<script type="module" src="/site/page-events.js"></script>',
    options.script ? '<script type="module" src="/lib/dance-anyway.js"></script>' : '',
    '</body></html>',
  ].join('\n');
}

// The page's own script (an external file: the CSP forbids inline ones) records events.
const PAGE_EVENTS_JS = `
window.__events = [];
for (const el of document.querySelectorAll('dance-anyway')) {
  for (const type of ['ready', 'progress', 'error', 'ended']) {
    el.addEventListener(type, (e) => window.__events.push({ id: el.id, type, detail: e.detail }));
  }
}
`;

const TWO_WIDGETS = [
  '<dance-anyway id="a" src="/site/song-a.mp3" seed="1" autoplay controls></dance-anyway>',
  '<dance-anyway id="b" src="/site/song-b.mp3" seed="2" autoplay character="stick"></dance-anyway>',
].join('\n');

beforeAll(async () => {
  workDir = await mkdtemp(path.join(tmpdir(), 'embed-widget-'));
  const libDir = path.join(workDir, 'lib');
  const siteDir = path.join(workDir, 'site');
  await mkdir(siteDir, { recursive: true });
  await build({ configFile: path.join(repoRoot, 'vite.lib.config.ts'), build: { outDir: libDir, emptyOutDir: true }, logLevel: 'warn' });
  // Short songs of our own, so two whole dances generate quickly on the shared worker.
  for (const [name, seconds, bpm] of [['song-a', 8, 120], ['song-b', 7, 100]] as const) {
    const song = renderSong(longSong(seconds, { bpm, seed: bpm }));
    await writeFile(path.join(siteDir, `${name}.mp3`), await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 128 }));
  }
  // 16 s: three generation windows, so frames two windows past an edit exist.
  const editSong = renderSong(longSong(16, { bpm: 120, seed: 7 }));
  await writeFile(path.join(siteDir, 'song-edit.mp3'), await encodeMp3(editSong.channels, editSong.sampleRateHz, { bitrateKbps: 128 }));
  // The beats as the widget's analysis finds them (the same modules, under Node).
  const beats = (await analyzeFile(path.join(siteDir, 'song-edit.mp3'))).beatTimesSeconds.map((t) => Math.floor(t * 10 + 0.5));
  editedBeatFrame = beats.find((f) => f >= 25 && f <= 45) ?? 0;
  await writeFile(path.join(siteDir, 'edits.html'), pageHtml({ script: true, css: ['/site/page.css'], widgets: [
    '<dance-anyway id="plain" src="/site/song-edit.mp3" seed="3"></dance-anyway>',
    `<dance-anyway id="edited" src="/site/song-edit.mp3" seed="3" edits="${editedBeatFrame}d4567"></dance-anyway>`,
  ].join('\n') }));
  await writeFile(path.join(siteDir, 'page.css'), PAGE_CSS);
  await writeFile(path.join(siteDir, 'hostile.css'), HOSTILE_CSS);
  await writeFile(path.join(siteDir, 'page-events.js'), PAGE_EVENTS_JS);
  await writeFile(path.join(siteDir, 'index.html'), pageHtml({ script: true, css: ['/site/page.css'], widgets: TWO_WIDGETS }));
  await writeFile(path.join(siteDir, 'plain.html'), pageHtml({ script: false, css: ['/site/page.css'], widgets: TWO_WIDGETS }));
  await writeFile(
    path.join(siteDir, 'hostile.html'),
    pageHtml({ script: true, css: ['/site/page.css', '/site/hostile.css'], widgets: '<dance-anyway id="h" src="/site/song-missing.mp3" controls></dance-anyway>' }),
  );
  await writeFile(
    path.join(siteDir, 'calm.html'),
    pageHtml({ script: true, css: ['/site/page.css'], widgets: '<dance-anyway id="h" src="/site/song-missing.mp3" controls></dance-anyway>' }),
  );
  // Random bytes behind an MPEG frame header: the browser would decode seconds of noise from it.
  await writeFile(path.join(siteDir, 'not-really.mp3'), headerThenNoise(new Uint8Array(MPEG_FRAME_HEADER), 200_000, 21));
  await writeFile(
    path.join(siteDir, 'damaged.html'),
    pageHtml({ script: true, css: ['/site/page.css'], widgets: '<dance-anyway id="d" src="/site/not-really.mp3" controls></dance-anyway>' }),
  );
  // The widget's default models folder is ../models/ from the script: /models/ here.
  await symlink(path.join(repoRoot, 'public/models'), path.join(workDir, 'models'));
  // Plain Node HTTP, the app's strict CSP on every response.
  server = await serveWithCsp(workDir);
  await writeFile(
    path.join(siteDir, 'bad-models.html'),
    pageHtml({ script: true, css: ['/site/page.css'], widgets: '<dance-anyway id="m" src="/site/song-b.mp3" models="/nowhere/"></dance-anyway>' }),
  );
  browser = await launchChromium({ extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
});

afterAll(async () => {
  await browser?.close();
  await server?.close();
  if (workDir) await rm(workDir, { recursive: true, force: true });
});

async function open(pathName: string): Promise<{ context: BrowserContext; page: Page; problems: PageProblems; requests: string[] }> {
  const context = await browser.newContext({ viewport: { width: 800, height: 900 } });
  const requests: string[] = [];
  // Context-wide, so the workers' fetches (models, wasm) are counted too.
  context.on('request', (request) => requests.push(new URL(request.url()).pathname));
  const page = await context.newPage();
  const problems = watchPage(page);
  await page.goto(new URL(pathName, server.url).href);
  return { context, page, problems, requests };
}

describe('<dance-anyway> on a static page', () => {
  it('two widgets share one model runtime, both get ready and dance, the page styles stay as they were', async () => {
    const plain = await open('/site/plain.html');
    const before = await pageStyleSnapshot(plain.page);
    await plain.context.close();

    const { context, page, problems, requests } = await open('/site/index.html');
    try {
      await page.waitForFunction(() => {
        const events = (window as unknown as { __events: { id: string; type: string }[] }).__events;
        const failed = events.find((e) => e.type === 'error');
        if (failed) return true;
        return ['a', 'b'].every((id) => events.some((e) => e.id === id && e.type === 'ready'));
      }, undefined, { timeout: 110_000, polling: 250 });
      const events = await page.evaluate(() => (window as unknown as { __events: { id: string; type: string; detail: unknown }[] }).__events);
      expect(events.filter((e) => e.type === 'error')).toEqual([]);
      for (const id of ['a', 'b']) {
        const ready = events.find((e) => e.id === id && e.type === 'ready');
        expect(ready?.detail).toMatchObject({ backend: expect.stringMatching(/^(wasm|webgpu)$/) });
        const stages = new Set(events.filter((e) => e.id === id && e.type === 'progress').map((e) => (e.detail as { stage: string }).stage));
        expect([...stages].sort()).toEqual(['analysing', 'decoding', 'fetching', 'generating', 'models']);
      }

      // One runtime: each model file and each worker script came over the network once.
      for (const file of ['spec.json', 'seeds.json', 'bps.onnx', 'rps.onnx', 'traj.onnx']) {
        expect(requests.filter((r) => r === `/models/${file}`), file).toHaveLength(1);
      }
      expect(requests.filter((r) => /generation\.worker-[\w-]+\.js$/.test(r))).toHaveLength(1);
      expect(requests.filter((r) => /\.wasm$/.test(r))).toHaveLength(1);

      // Both dance: the pose each widget draws changes as its song plays (song time drives
      // the pose). Each song is restarted first: the songs are short and may have ended.
      for (const id of ['a', 'b']) {
        await page.evaluate(async (hostId) => {
          const widget = document.getElementById(hostId) as HTMLElement & { pause(): void; play(): Promise<void>; currentTime: number };
          widget.pause();
          widget.currentTime = 0;
          await widget.play();
        }, id);
        const first = await waitForWidgetPose(page, id, 0.3);
        const later = await waitForWidgetPose(page, id, first.timeSeconds + 1);
        expect(first.jointNames, `widget ${id} joints`).toContain('left_wrist');
        expect(first.positionsMetres.every(Number.isFinite), `widget ${id} pose is finite`).toBe(true);
        expect(largestJointMoveMetres(first, later), `widget ${id}: a joint moved from ${first.timeSeconds} s to ${later.timeSeconds} s`).toBeGreaterThan(0.05);
      }
      // The song plays to its end: 'ended' once.
      await page.waitForFunction(() => (window as unknown as { __events: { id: string; type: string }[] }).__events.some((e) => e.id === 'b' && e.type === 'ended'), undefined, { timeout: 20_000 });

      // Mounted and dancing, the widgets changed nothing of the page's own styles or layout.
      expect(await pageStyleSnapshot(page)).toEqual(before);

      // Sized by CSS: the canvas follows the host's box, at the stage's pixel ratio (the
      // window's; half that where WebGL is software-rendered: stage.ts SOFTWARE_RENDER_SCALE).
      const [ratio, dpr] = await page.evaluate(() => {
        const canvas = document.getElementById('a')!.shadowRoot!.querySelector('canvas')!;
        return [canvas.width / canvas.clientWidth, Math.min(devicePixelRatio, 2)];
      });
      expect([dpr, dpr * SOFTWARE_RENDER_SCALE]).toContain(ratio);
      await page.evaluate(() => {
        const a = document.getElementById('a')!;
        a.style.width = '400px';
        a.style.height = '200px';
      });
      await page.waitForFunction((r) => {
        const canvas = document.getElementById('a')!.shadowRoot!.querySelector('canvas')!;
        return canvas.clientWidth === 400 && canvas.clientHeight === 200 && canvas.width === Math.round(400 * r) && canvas.height === Math.round(200 * r);
      }, ratio, { timeout: 10_000 });

      expect(problems.list).toEqual([]);
    } finally {
      await context.close();
    }
  });

  it('the edits attribute dances the edited dance: the edited beat takes another pose, the frames past the re-seeded window are the same', async () => {
    expect(editedBeatFrame, 'song-edit.mp3 has a beat in frames 25-45').toBeGreaterThan(0);
    const { context, page, problems } = await open('/site/edits.html');
    try {
      await page.waitForFunction(() => {
        const events = (window as unknown as { __events: { id: string; type: string }[] }).__events;
        return events.some((e) => e.type === 'error') || ['plain', 'edited'].every((id) => events.some((e) => e.id === id && e.type === 'ready'));
      }, undefined, { timeout: 110_000, polling: 250 });
      expect(await page.evaluate(() => (window as unknown as { __events: { type: string; detail: unknown }[] }).__events.filter((e) => e.type === 'error'))).toEqual([]);
      await page.waitForFunction(() => ['plain', 'edited'].every((id) => (document.getElementById(id) as HTMLElement & { complete: boolean }).complete), undefined, { timeout: 110_000, polling: 250 });
      /** Both widgets paused at song time t: the poses they draw there. */
      const posesAt = async (t: number): Promise<WidgetPose[]> => {
        const poses: WidgetPose[] = [];
        for (const id of ['plain', 'edited']) {
          await page.evaluate(([hostId, time]) => {
            const widget = document.getElementById(hostId) as HTMLElement & { pause(): void; currentTime: number };
            widget.pause();
            widget.currentTime = time;
          }, [id, t] as const);
          const handle = await page.waitForFunction(([hostId, time]) => {
            const pose = (document.getElementById(hostId) as HTMLElement & { pose: { timeSeconds: number; jointNames: string[]; positionsMetres: Float32Array } | null }).pose;
            return pose && Math.abs(pose.timeSeconds - time) < 1e-3 ? { timeSeconds: pose.timeSeconds, jointNames: pose.jointNames, positionsMetres: Array.from(pose.positionsMetres) } : null;
          }, [id, t] as const, { timeout: 30_000, polling: 50 });
          poses.push((await handle.jsonValue()) as WidgetPose);
        }
        return poses;
      };
      const [plainBeat, editedBeat] = await posesAt(editedBeatFrame / 10);
      expect(largestJointMoveMetres(plainBeat, editedBeat), 'the edited beat\'s pose moved').toBeGreaterThan(0.03);
      // The edit regenerates window 0 and re-seeds window 1, whose last frames are held:
      // from frame 100 on the dance is the unedited one.
      const [plainLater, editedLater] = await posesAt(13);
      expect(largestJointMoveMetres(plainLater, editedLater)).toBeLessThan(1e-5);
      expect(problems.list).toEqual([]);
    } finally {
      await context.close();
    }
  }, 240_000);

  it('a hostile page style does not reach inside; a missing song gives an error event that says what to check', async () => {
    const snapshots = [];
    for (const name of ['calm', 'hostile']) {
      const { context, page, problems } = await open(`/site/${name}.html`);
      try {
        await page.waitForFunction(() => (window as unknown as { __events: { type: string }[] }).__events.some((e) => e.type === 'error'), undefined, { timeout: 30_000 });
        const error = await page.evaluate(() => (window as unknown as { __events: { type: string; detail: { message: string } }[] }).__events.find((e) => e.type === 'error')!.detail.message);
        expect(error).toMatch(/song-missing\.mp3: HTTP 404\. Check the src attribute/);
        expect(await page.locator('#h .status').textContent()).toBe(error);
        snapshots.push(await shadowStyleSnapshot(page, 'h'));
        // The expected 404 shows twice: the failed response and Chromium's console line for it.
        expect(problems.list.filter((p) => !p.includes('song-missing.mp3') && !p.includes('status of 404'))).toEqual([]);
      } finally {
        await context.close();
      }
    }
    expect(snapshots[1]).toEqual(snapshots[0]);
  });

  it('a song that is mostly not audio gives an error event that says so, and no dance', async () => {
    const { context, page, problems } = await open('/site/damaged.html');
    try {
      await page.waitForFunction(() => (window as unknown as { __events: { type: string }[] }).__events.some((e) => e.type === 'error'), undefined, { timeout: 60_000 });
      const message = await page.evaluate(() => (window as unknown as { __events: { type: string; detail: { message: string } }[] }).__events.find((e) => e.type === 'error')!.detail.message);
      expect(message).toMatch(DAMAGED);
      expect(message).toContain('"not-really.mp3"');
      expect(await page.locator('#d .status').textContent()).toBe(message);
      expect(await page.evaluate(() => (document.getElementById('d') as HTMLElement & { readyState: string }).readyState)).toBe('error');
      expect(problems.list).toEqual([]);
    } finally {
      await context.close();
    }
  });

  it('models that cannot be loaded give an error that names the models attribute and the missing file', async () => {
    const { context, page, problems } = await open('/site/bad-models.html');
    try {
      await page.waitForFunction(() => (window as unknown as { __events: { type: string }[] }).__events.some((e) => e.type === 'error'), undefined, { timeout: 60_000 });
      const message = await page.evaluate(() => (window as unknown as { __events: { type: string; detail: { message: string } }[] }).__events.find((e) => e.type === 'error')!.detail.message);
      expect(message).toMatch(/\/nowhere\/spec\.json: HTTP 404/);
      expect(message).toMatch(/Check the models attribute/);
      expect(await page.evaluate(() => (document.getElementById('m') as HTMLElement & { readyState: string }).readyState)).toBe('error');
      expect(problems.list.filter((p) => !p.includes('/nowhere/') && !p.includes('status of 404'))).toEqual([]);
    } finally {
      await context.close();
    }
  });
});
