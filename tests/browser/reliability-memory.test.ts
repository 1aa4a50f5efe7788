// A long session: a 5-minute song, then 10 cycles of a new dance (with a short play and
// pause, so audio nodes are made and dropped; every 2nd cycle the song is chosen again,
// so decoding and analysis run too). Memory must stay flat: after cycle 10 it may exceed
// cycle 3 by a bounded amount only. (It was 20 cycles with a new song every 5th: the
// same 4 song loads between the compared cycles, in half the time; every measure was flat
// from cycle 3 on, page heap +0.4 MB over 17 cycles.) Measured after forced garbage collection:
//   - the page's JS heap (CDP HeapProfiler.collectGarbage + Performance.getMetrics),
//     and its DOM node and listener counts;
//   - each worker's JS heap and ArrayBuffer storage (CDP attached to the workers:
//     HeapProfiler.collectGarbage + Runtime.getHeapUsage);
//   - the resident memory of this browser's renderer processes (ps), which holds what
//     the JS heaps do not (onnxruntime's WebAssembly memory, AudioBuffers), and of its
//     GPU process (WebGL buffers and textures; SwiftShader here).
// Runs the production build (Vite's dev server reloads pages when web/ is edited).
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { Browser, CDPSession, Page } from 'playwright-core';
import { launchChromium, watchPage, type PageProblems } from '../helpers/browser.ts';
import { buildApp, serveWithCsp, type CspServer } from '../helpers/csp-server.ts';
import { encodeMp3, longSong, renderSong } from '../../scripts/songs/index.ts';
import { waitForDance, waitForEngine } from './app-helpers.ts';

const CYCLES = 10;
/** Every this many cycles the song is chosen again (decoded and analysed anew). */
const SONG_EVERY = 2;
const SONG_SECONDS = 300;
const MB = 1024 * 1024;
/** The bounds: growth from cycle 3 to the last cycle. */
const MAX_PAGE_HEAP_GROWTH = 20 * MB;
const MAX_WORKER_HEAP_GROWTH = 20 * MB;
const MAX_RSS_GROWTH = 150 * MB;
const MAX_GPU_RSS_GROWTH = 150 * MB;

let app: Awaited<ReturnType<typeof buildApp>>;
let server: CspServer;
let browser: Browser;
let page: Page;
let cdp: CDPSession;
let problems: PageProblems;
let dir = '';
let songFile = '';

interface Sample {
  cycle: number;
  pageHeap: number;
  workerHeap: number;
  workers: number;
  rss: number;
  gpuRss: number;
  nodes: number;
  listeners: number;
  seconds: number;
}

/** Resident memory of this browser's processes of one type ('renderer', 'gpu-process'), bytes. */
function processRss(type: string): number {
  const table = execFileSync('ps', ['-eo', 'pid=,ppid=,rss=,args='], { encoding: 'utf8' });
  const rows = table.split('\n').filter(Boolean).map((line) => {
    const [pid, ppid, rss, ...args] = line.trim().split(/\s+/);
    return { pid: Number(pid), ppid: Number(ppid), rssKb: Number(rss), args: args.join(' ') };
  });
  const mine = new Set([process.pid]);
  for (let grew = true; grew; ) {
    grew = false;
    for (const row of rows) if (mine.has(row.ppid) && !mine.has(row.pid)) { mine.add(row.pid); grew = true; }
  }
  return rows.filter((r) => mine.has(r.pid) && r.args.includes(`--type=${type}`)).reduce((sum, r) => sum + r.rssKb * 1024, 0);
}

/** The page's dedicated workers, attached through its CDP session (non-flat sessions). */
const workerSessions = new Map<string, string>();
let nextMessageId = 1;
const replies = new Map<number, (result: unknown) => void>();

async function attachWorkers(): Promise<void> {
  cdp.on('Target.attachedToTarget', (event: { sessionId: string; targetInfo: { type: string; url: string } }) => {
    if (event.targetInfo.type === 'worker') workerSessions.set(event.sessionId, event.targetInfo.url);
  });
  cdp.on('Target.detachedFromTarget', (event: { sessionId: string }) => workerSessions.delete(event.sessionId));
  cdp.on('Target.receivedMessageFromTarget', (event: { message: string }) => {
    const message = JSON.parse(event.message) as { id?: number; result?: unknown; error?: unknown };
    if (message.id !== undefined) replies.get(message.id)?.(message.result ?? message.error);
  });
  await cdp.send('Target.setAutoAttach', { autoAttach: true, waitForDebuggerOnStart: false, flatten: false });
}

function callWorker<T>(sessionId: string, method: string): Promise<T> {
  const id = nextMessageId++;
  return new Promise<T>((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`${method} on a worker got no reply`)), 30_000);
    replies.set(id, (result) => { clearTimeout(timer); replies.delete(id); resolve(result as T); });
    void cdp.send('Target.sendMessageToTarget', { sessionId, message: JSON.stringify({ id, method, params: {} }) });
  });
}

async function measure(cycle: number, seconds: number): Promise<Sample> {
  let workerHeap = 0;
  for (const sessionId of workerSessions.keys()) {
    await callWorker(sessionId, 'HeapProfiler.collectGarbage');
    const usage = await callWorker<{ usedSize: number; backingStorageSize?: number }>(sessionId, 'Runtime.getHeapUsage');
    workerHeap += usage.usedSize + (usage.backingStorageSize ?? 0);
  }
  const workers = workerSessions.size;
  await cdp.send('HeapProfiler.collectGarbage');
  const { metrics } = (await cdp.send('Performance.getMetrics')) as { metrics: { name: string; value: number }[] };
  const metric = (name: string): number => metrics.find((m) => m.name === name)?.value ?? Number.NaN;
  return { cycle, pageHeap: metric('JSHeapUsedSize'), workerHeap, workers, rss: processRss('renderer'), gpuRss: processRss('gpu-process'), nodes: metric('Nodes'), listeners: metric('JSEventListeners'), seconds };
}

beforeAll(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'reliability-memory-'));
  songFile = path.join(dir, 'five-minutes.mp3');
  // Mono 22.05 kHz: half the synthesis and encoding time of a CD-rate song; the app's path is the same.
  const song = renderSong(longSong(SONG_SECONDS, { seed: 11, sampleRateHz: 22050, channelCount: 1 }));
  writeFileSync(songFile, await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 64 }));
  app = await buildApp();
  server = await serveWithCsp(app.outDir);
  browser = await launchChromium({ extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
  const context = await browser.newContext();
  page = await context.newPage();
  problems = watchPage(page);
  await page.goto(server.url);
  await waitForEngine(page);
  cdp = await context.newCDPSession(page);
  await cdp.send('Performance.enable');
  await attachWorkers();
}, 240_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
  await app?.remove();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

describe('a long session', () => {
  it(`${CYCLES} new dances on a ${SONG_SECONDS / 60}-minute song keep memory flat`, async () => {
    const samples: Sample[] = [];
    await page.setInputFiles('#song-input', songFile);
    await waitForDance(page, 300_000);
    samples.push(await measure(0, 0));
    for (let cycle = 1; cycle <= CYCLES; cycle++) {
      const started = performance.now();
      if (cycle % SONG_EVERY === 0) await page.setInputFiles('#song-input', { name: 'five-minutes.mp3', mimeType: 'audio/mpeg', buffer: readFileSync(songFile) });
      else await page.click('#new-dance');
      await waitForDance(page, 120_000);
      await page.click('#play-button');
      await page.waitForFunction(() => document.getElementById('play-button')?.getAttribute('aria-pressed') === 'true');
      await page.click('#play-button');
      samples.push(await measure(cycle, (performance.now() - started) / 1000));
    }
    const table = samples.map((s) => `cycle ${String(s.cycle).padStart(2)}: page heap ${(s.pageHeap / MB).toFixed(1)} MB, workers (${s.workers}) ${(s.workerHeap / MB).toFixed(1)} MB, renderer RSS ${(s.rss / MB).toFixed(0)} MB, GPU process RSS ${(s.gpuRss / MB).toFixed(0)} MB, nodes ${s.nodes}, listeners ${s.listeners}, ${s.seconds.toFixed(1)} s`);
    console.log(`[reliability] memory per cycle:\n  ${table.join('\n  ')}`);
    const third = samples[3];
    const last = samples[CYCLES];
    expect(last.pageHeap - third.pageHeap).toBeLessThan(MAX_PAGE_HEAP_GROWTH);
    expect(last.workerHeap - third.workerHeap).toBeLessThan(MAX_WORKER_HEAP_GROWTH);
    expect(last.rss - third.rss).toBeLessThan(MAX_RSS_GROWTH);
    expect(last.gpuRss - third.gpuRss).toBeLessThan(MAX_GPU_RSS_GROWTH);
    expect(third.workers).toBeGreaterThanOrEqual(2); // the analysis and generation workers were measured
    expect(last.nodes - third.nodes).toBeLessThan(200);
    expect(last.workers).toBe(third.workers); // no worker left behind per song
    expect(problems.list).toEqual([]);
  }, 900_000);
});
