// Drives the built app (vite build + vite preview) in headless Chromium as a person does,
// and reads back the journey marks (web/util/journey-marks.ts) of the page and of both
// workers on one clock: milliseconds since the page's navigation started.
import { execFile } from 'node:child_process';
import { mkdir, mkdtemp, rm, symlink, writeFile } from 'node:fs/promises';
import { promisify } from 'node:util';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { Browser, Page, Worker } from 'playwright-core';
import { build, preview, type PreviewServer } from 'vite';
import { launchChromium, repoRoot, watchPage } from '../tests/helpers/browser.ts';
import { longSong, renderSong } from '../scripts/songs/index.ts';
import { encodeMp3 } from '../scripts/songs/lossy.ts';
import { JOURNEY_MARK_PREFIX } from '../web/util/journey-marks.ts';

/** Every journey mark of every thread, as ms since navigation start, in time order per name. */
export interface JourneyTimeline {
  readonly marks: ReadonlyMap<string, readonly number[]>;
  /** The page's `load` event, ms since navigation start. */
  readonly loadEventMs: number;
  /** The onnxruntime .wasm fetches of the generation worker: file, start and end (ms). */
  readonly wasmFetches: readonly { file: string; startMs: number; endMs: number }[];
}

export interface RenderingFacts {
  readonly webglRenderer: string;
  readonly webglSoftware: boolean;
  readonly webgpu: string;
  readonly webgpuSoftware: boolean | null;
}

export interface BuiltApp {
  /** What was built: 'working tree' or the git ref. */
  readonly label: string;
  readonly url: string;
  close(): Promise<void>;
}

const execFileAsync = promisify(execFile);

/**
 * Builds the app into a temporary folder (dist/ of others untouched) and serves it with
 * vite preview. With `ref`, the app as committed at that git ref (its files from
 * `git archive`, this checkout's node_modules): a baseline measured in the same run.
 */
export async function startBuiltApp(ref: string | null = null): Promise<BuiltApp> {
  const folder = await mkdtemp(path.join(tmpdir(), 'bench-journey-app-'));
  let root = repoRoot;
  if (ref !== null) {
    root = path.join(folder, 'src');
    await mkdir(root);
    const archive = path.join(folder, 'src.tar');
    await execFileAsync('git', ['-C', repoRoot, 'archive', '--format=tar', '-o', archive, ref]);
    await execFileAsync('tar', ['-xf', archive, '-C', root]);
    await symlink(path.join(repoRoot, 'node_modules'), path.join(root, 'node_modules'), 'dir');
  }
  const outDir = path.join(folder, 'dist');
  const configFile = path.join(root, 'vite.config.ts');
  await build({ configFile, root: path.join(root, 'web'), build: { outDir, emptyOutDir: true }, logLevel: 'error' });
  const server: PreviewServer = await preview({ configFile, root: path.join(root, 'web'), build: { outDir }, preview: { port: 0, host: '127.0.0.1', strictPort: false }, logLevel: 'error' });
  const address = server.httpServer.address();
  if (!address || typeof address === 'string') throw new Error('vite preview has no TCP address');
  return {
    label: ref ?? 'working tree',
    url: `http://127.0.0.1:${address.port}/`,
    close: async () => {
      await server.close();
      await rm(folder, { recursive: true, force: true });
    },
  };
}

/** A 48 kHz stereo mp3, as a person's song usually is (the decoder and the resampler both work). */
export async function writeSong(songSeconds: number): Promise<{ file: string; remove(): Promise<void> }> {
  const folder = await mkdtemp(path.join(tmpdir(), 'bench-journey-song-'));
  const rendered = renderSong(longSong(songSeconds, { sampleRateHz: 48_000 }));
  const file = path.join(folder, `song-${songSeconds}s.mp3`);
  await writeFile(file, await encodeMp3(rendered.channels, rendered.sampleRateHz, { bitrateKbps: 192 }));
  return { file, remove: () => rm(folder, { recursive: true, force: true }) };
}

// Page code is plain text: tsx's helpers (e.g. __name) do not exist inside the page.
const READ_MARKS = `(() => ({
  origin: performance.timeOrigin,
  marks: performance.getEntriesByType('mark').filter((m) => m.name.startsWith(${JSON.stringify(JOURNEY_MARK_PREFIX)})).map((m) => [m.name, m.startTime]),
  resources: performance.getEntriesByType('resource').filter((r) => r.name.endsWith('.wasm')).map((r) => [r.name, r.startTime, r.responseEnd]),
  loadEvent: performance.getEntriesByType('navigation')[0]?.loadEventStart ?? NaN,
}))()`;

interface ThreadMarks {
  origin: number;
  marks: [string, number][];
  resources: [string, number, number][];
  loadEvent: number;
}

function isGenerationWorker(worker: Worker): boolean {
  return /generation\.worker/.test(worker.url());
}

export async function readTimeline(page: Page): Promise<JourneyTimeline> {
  const pageMarks = await page.evaluate<ThreadMarks>(READ_MARKS);
  const threads = [{ thread: pageMarks, generation: false }];
  for (const worker of page.workers()) {
    threads.push({ thread: await worker.evaluate<ThreadMarks>(READ_MARKS), generation: isGenerationWorker(worker) });
  }
  const marks = new Map<string, number[]>();
  const wasmFetches: { file: string; startMs: number; endMs: number }[] = [];
  for (const { thread, generation } of threads) {
    // Each thread's clock starts at its own time origin: move every mark onto the page's.
    const shift = thread.origin - pageMarks.origin;
    for (const [name, at] of thread.marks) {
      const key = name.slice(JOURNEY_MARK_PREFIX.length);
      marks.set(key, [...(marks.get(key) ?? []), at + shift]);
    }
    if (generation) {
      for (const [url, start, end] of thread.resources) wasmFetches.push({ file: path.basename(new URL(url).pathname), startMs: start + shift, endMs: end + shift });
    }
  }
  for (const times of marks.values()) times.sort((a, b) => a - b);
  return { marks, loadEventMs: pageMarks.loadEvent, wasmFetches };
}

/** How many times `name` has been marked on the page. */
function markCount(page: Page, name: string): Promise<number> {
  return page.evaluate<number>(`performance.getEntriesByName(${JSON.stringify(JOURNEY_MARK_PREFIX + name)}).length`);
}

/** Waits for the `count`-th mark `name` on the page; a shown alert fails at once with its text. */
async function waitForMark(page: Page, name: string, count: number, timeoutMs: number): Promise<void> {
  const handle = await page.waitForFunction(
    `(() => {
      const alert = document.getElementById('alert');
      if (alert && !alert.hidden && alert.textContent.trim()) return 'alert: ' + alert.textContent.trim();
      return performance.getEntriesByName(${JSON.stringify(JOURNEY_MARK_PREFIX + name)}).length >= ${count} ? 'ok' : false;
    })()`,
    undefined,
    { timeout: timeoutMs, polling: 50 },
  );
  const outcome = String(await handle.jsonValue());
  if (outcome !== 'ok') throw new Error(`the page showed an alert while waiting for "${name}": ${outcome.slice(7)}`);
}

/** Gives the song as a person does: through the page's file chooser. */
async function giveSong(page: Page, songFile: string): Promise<void> {
  await page.setInputFiles('#song-input', songFile);
}

export interface JourneyOptions {
  /** Give the song as soon as the page can take it, before the engine is ready. */
  readonly dropAtOnce: boolean;
  /** Songs one after another on the same page (the second is the warm case). */
  readonly songs: number;
  /** Milliseconds between engine ready and the first song (a person picking a file); default 0. */
  readonly pickMs?: number;
}

/** One cold visit in a fresh browser (empty cache, no service worker yet). */
export async function runJourney(app: BuiltApp, songFile: string, options: JourneyOptions): Promise<JourneyTimeline> {
  const browser: Browser = await launchChromium();
  try {
    const context = await browser.newContext();
    const page = await context.newPage();
    const problems = watchPage(page);
    await page.goto(app.url, { waitUntil: options.dropAtOnce ? 'domcontentloaded' : 'load', timeout: 300_000 });
    // Generous limits: on the shared 2-core machine under load a cold start took over a minute.
    if (!options.dropAtOnce) await waitForMark(page, 'engine:ready', 1, 600_000);
    if (!options.dropAtOnce && (options.pickMs ?? 0) > 0) await page.waitForTimeout(options.pickMs ?? 0);
    for (let song = 1; song <= options.songs; song++) {
      await page.waitForSelector('#song-input', { state: 'attached' });
      const before = await markCount(page, 'song:complete');
      await giveSong(page, songFile);
      await waitForMark(page, 'song:complete', before + 1, 600_000);
      // The moment Play was seen enabled is marked a frame after "complete" at the latest.
      await waitForMark(page, 'song:play-shown', song, 60_000);
    }
    await waitForMark(page, 'engine:ready', 1, 600_000);
    const timeline = await readTimeline(page);
    if (problems.list.length > 0) throw new Error(`the page reported problems: ${problems.list.join('; ')}`);
    return timeline;
  } finally {
    await browser.close();
  }
}

/** What drew the 3D view and what WebGPU offered, in this Chromium. */
export async function renderingFacts(app: BuiltApp): Promise<RenderingFacts> {
  const browser = await launchChromium();
  try {
    const page = await browser.newPage();
    await page.goto(`${app.url}docs.html`);
    return await page.evaluate<RenderingFacts>(`(async () => {
      const gl = document.createElement('canvas').getContext('webgl2');
      const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
      const webglRenderer = gl ? String(info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER)) : 'no WebGL2';
      let webgpu = 'navigator.gpu undefined';
      let webgpuSoftware = null;
      if (navigator.gpu) {
        const adapter = await navigator.gpu.requestAdapter();
        if (!adapter) webgpu = 'requestAdapter() returned null (no adapter)';
        else {
          webgpuSoftware = Boolean(adapter.info?.isFallbackAdapter);
          webgpu = [adapter.info?.vendor, adapter.info?.architecture, adapter.info?.description].filter(Boolean).join(' ') || 'adapter';
        }
      }
      return { webglRenderer, webglSoftware: /swiftshader|llvmpipe|software/i.test(webglRenderer), webgpu, webgpuSoftware };
    })()`);
  } finally {
    await browser.close();
  }
}
