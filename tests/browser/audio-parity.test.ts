// The analysis worker in headless Chromium computes the same features as Node for the
// same PCM (a WAV both sides decode exactly), and close ones for an MP3 (two different
// decoders: mpg123 under Node, Chromium's FFmpeg in the page).
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { Page } from 'playwright-core';
import type { Connect, ViteDevServer } from 'vite';
import { afterAll, beforeAll, expect, test } from 'vitest';
import { analyzeFile } from '../../web/audio/analyze-file.ts';
import type { AudioAnalysis } from '../../web/audio/analyze.ts';
import { FEATURE_DIM, FEATURE_LAYOUT } from '../../web/audio/constants.ts';
import { encodeWav, projectSong, renderSong } from '../../scripts/songs/index.ts';
import { openPage, repoRoot, startAppServer, type BrowserSession } from '../helpers/browser.ts';

type ClientModule = typeof import('../../web/audio/client.ts');

interface PageAnalysis {
  durationSeconds: number;
  tempoBpm: number;
  beatFrames: number[];
  analysisFrames: number;
  motionFrames: number;
  analysis: number[];
  motion: number[];
  progress: number[];
  error: { name: string; code: string; userMessage: string } | null;
}

let server: ViteDevServer;
let url: string;
let session: BrowserSession;
let dir = '';
let wavBytes: Uint8Array;

beforeAll(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'audio-parity-'));
  const song = renderSong(projectSong('tempo-jump'));
  wavBytes = encodeWav(song.channels, song.sampleRateHz);
  writeFileSync(path.join(dir, 'tempo-jump.wav'), wavBytes);
  ({ server, url } = await startAppServer());
  session = await openPage(url);
  await session.page.route('**/__audio-test__/**', (route) => {
    const name = route.request().url().split('/').pop() ?? '';
    if (name === 'tempo-jump.wav') return route.fulfill({ status: 200, contentType: 'audio/wav', body: Buffer.from(wavBytes) });
    if (name === 'not-audio.mp3') return route.fulfill({ status: 200, contentType: 'audio/mpeg', body: 'this is text, not audio\n'.repeat(40) });
    if (name === 'corrupt.mp3') {
      const bytes = Buffer.alloc(40000);
      bytes.set([0xff, 0xfb, 0x90, 0x64]); // an MP3 frame header, then noise
      for (let i = 4; i < bytes.length; i++) bytes[i] = (i * 2654435761) >>> 24;
      return route.fulfill({ status: 200, contentType: 'audio/mpeg', body: bytes });
    }
    return route.fulfill({ status: 404, body: 'no such fixture' });
  });
  await session.page.addScriptTag({ type: 'module', content: "import * as client from '/audio/client.ts'; window.audioClient = client;" });
  // The whole-song analysis on the page's own thread, one stage after the other (the Node CLI's code).
  await session.page.addScriptTag({ type: 'module', content: "import * as analyze from '/audio/analyze.ts'; window.audioAnalyze = analyze;" });
  await session.page.waitForFunction(() => 'audioClient' in window && 'audioAnalyze' in window);
});

afterAll(async () => {
  await session?.close();
  await server?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

async function analyzeInPage(page: Page, fileUrl: string): Promise<PageAnalysis> {
  return page.evaluate(async (address) => {
    const { AudioAnalyzerClient } = (window as unknown as { audioClient: ClientModule }).audioClient;
    const client = new AudioAnalyzerClient();
    const progress: number[] = [];
    try {
      const bytes = await (await fetch(address)).arrayBuffer();
      const r = await client.analyzeFile(bytes, address.split('/').pop() ?? 'file', { onProgress: (p) => progress.push(p.fraction) });
      return {
        durationSeconds: r.durationSeconds,
        tempoBpm: r.tempoBpm,
        beatFrames: Array.from(r.beatFrames),
        analysisFrames: r.analysisFrames,
        motionFrames: r.motionFrames,
        analysis: Array.from(r.analysis),
        motion: Array.from(r.motion),
        progress,
        error: null,
      };
    } catch (e) {
      const err = e as { name?: string; code?: string; userMessage?: string; message?: string };
      return {
        durationSeconds: 0, tempoBpm: 0, beatFrames: [], analysisFrames: 0, motionFrames: 0, analysis: [], motion: [], progress,
        error: { name: err.name ?? '', code: err.code ?? '', userMessage: err.userMessage ?? err.message ?? '' },
      };
    } finally {
      client.dispose();
    }
  }, fileUrl);
}

/** Per feature block: max |page − node| / max |node|. */
function blockDifferences(page: number[], node: Float32Array, frames: number): Record<string, number> {
  const out: Record<string, number> = {};
  for (const block of FEATURE_LAYOUT) {
    let diff = 0;
    let scale = 0;
    for (let t = 0; t < frames; t++) {
      for (let j = 0; j < block.size; j++) {
        const i = t * FEATURE_DIM + block.offset + j;
        diff = Math.max(diff, Math.abs(page[i] - node[i]));
        scale = Math.max(scale, Math.abs(node[i]));
      }
    }
    out[block.name] = diff / scale;
  }
  return out;
}

function expectParity(page: PageAnalysis, node: AudioAnalysis, bound: number): Record<string, number> {
  expect(page.error).toBeNull();
  expect(page.analysisFrames).toBe(node.analysisFrames);
  expect(page.motionFrames).toBe(node.motionFrames);
  const analysis = blockDifferences(page.analysis, node.analysis, node.analysisFrames);
  const motion = blockDifferences(page.motion, node.motion, node.motionFrames);
  for (const [name, d] of Object.entries(analysis)) expect(d, `analysis ${name}`).toBeLessThanOrEqual(bound);
  for (const [name, d] of Object.entries(motion)) expect(d, `motion ${name}`).toBeLessThanOrEqual(bound);
  return analysis;
}

test('worker features equal the Node features for the same PCM (rel. diff ≤ 1e-4, identical beat frames)', async () => {
  const node = await analyzeFile(path.join(dir, 'tempo-jump.wav'));
  const page = await analyzeInPage(session.page, `${url}__audio-test__/tempo-jump.wav`);
  const diffs = expectParity(page, node, 1e-4);
  console.info('WAV parity, max relative difference per block:', JSON.stringify(diffs));
  expect(page.beatFrames).toEqual(Array.from(node.beatFrames));
  expect(page.tempoBpm).toBeCloseTo(node.tempoBpm, 6);
  expect(page.durationSeconds).toBe(node.durationSeconds);
  expect(page.progress.length).toBeGreaterThan(2);
  expect(page.progress.at(-1)).toBe(1);
  expect(session.problems.list).toEqual([]);
});

test('an MP3 decoded by Chromium gives nearly the Node features (two decoders: looser bound)', async () => {
  const node = await analyzeFile(path.join(repoRoot, 'public/songs/groove-120.mp3'));
  const page = await analyzeInPage(session.page, `${url}songs/groove-120.mp3`);
  const diffs = expectParity(page, node, 0.05);
  console.info('MP3 decode comparison, max relative difference per block:', JSON.stringify(diffs));
  const nodeBeats = Array.from(node.beatFrames);
  expect(page.beatFrames.length).toBe(nodeBeats.length);
  page.beatFrames.forEach((f, i) => expect(Math.abs(f - nodeBeats[i])).toBeLessThanOrEqual(1));
  expect(session.problems.list).toEqual([]);
});

test('the analysis worker and its feature worker give analyzeSamples\' result bit for bit, side by side', async () => {
  const page = session.page;
  const started: string[] = [];
  const onWorker = (worker: { url(): string }): void => void started.push(worker.url());
  page.on('worker', onWorker);
  for (const address of [`${url}__audio-test__/tempo-jump.wav`, `${url}songs/groove-120.mp3`]) {
    const outcome = await page.evaluate(async (fileUrl) => {
      const w = window as unknown as { audioClient: ClientModule; audioAnalyze: typeof import('../../web/audio/analyze.ts') };
      const { AudioAnalyzerClient, decodeInBrowser } = w.audioClient;
      const decoded = await decodeInBrowser(await (await fetch(fileUrl)).arrayBuffer(), fileUrl.split('/').pop() ?? 'file');
      // The same channels on this thread, one stage after the other (the Node CLI's code).
      const alone = await w.audioAnalyze.analyzeSamples(decoded.channels.map((c) => c.slice()), decoded.sampleRateHz);
      const client = new AudioAnalyzerClient();
      const single = new AudioAnalyzerClient({ oneWorker: true });
      try {
        const inOne = await single.analyzeChannels(decoded.channels.map((c) => c.slice()), decoded.sampleRateHz);
        const split = await client.analyzeChannels(decoded.channels, decoded.sampleRateHz);
        const same = (a: ArrayLike<number>, b: ArrayLike<number>): boolean =>
          a.length === b.length && Array.prototype.every.call(a, (v: number, i: number) => Object.is(v, b[i]));
        return {
          sampleRateHz: decoded.sampleRateHz,
          frames: split.analysisFrames,
          analysis: same(split.analysis, alone.analysis),
          motion: same(split.motion, alone.motion),
          beats: same(split.beatFrames, alone.beatFrames),
          tempo: split.tempoBpm === alone.tempoBpm,
          oneWorker: same(inOne.analysis, alone.analysis) && same(inOne.beatFrames, alone.beatFrames),
        };
      } finally {
        client.dispose();
        single.dispose();
      }
    }, address);
    expect(outcome.sampleRateHz, address).not.toBe(22050); // so the work is split between the workers
    expect(outcome.frames).toBeGreaterThan(1000);
    expect(outcome, address).toMatchObject({ analysis: true, motion: true, beats: true, tempo: true, oneWorker: true });
  }
  page.off('worker', onWorker);
  // Each two-worker client's analysis worker started its feature worker beside it, the
  // one-worker clients' none (Chromium reports nested workers too).
  expect(started.filter((u) => /analysis\.worker/.test(u))).toHaveLength(4);
  expect(started.filter((u) => /features\.worker/.test(u))).toHaveLength(2);
  expect(session.problems.list).toEqual([]);
});

test('where the feature worker cannot start, the analysis worker analyses alone: the same result, no page error', async () => {
  const page = session.page;
  let blocked = 0;
  // The dev server refuses the feature worker's script (a nested worker's fetch does not pass Playwright's routes).
  const block: Connect.NextHandleFunction = (req, res, next) => {
    if (!req.url?.includes('features.worker')) return next();
    blocked++;
    res.statusCode = 404;
    res.end('blocked by the test');
  };
  const stack = (server.middlewares as unknown as { stack: { route: string; handle: Connect.NextHandleFunction }[] }).stack;
  stack.unshift({ route: '', handle: block });
  try {
    const outcome = await page.evaluate(async (fileUrl) => {
      const w = window as unknown as { audioClient: ClientModule; audioAnalyze: typeof import('../../web/audio/analyze.ts') };
      const { AudioAnalyzerClient, decodeInBrowser } = w.audioClient;
      const decoded = await decodeInBrowser(await (await fetch(fileUrl)).arrayBuffer(), 'tempo-jump.wav');
      const alone = await w.audioAnalyze.analyzeSamples(decoded.channels.map((c) => c.slice()), decoded.sampleRateHz);
      const client = new AudioAnalyzerClient();
      try {
        // At once (the feature worker may still be failing to load) and again after it has failed.
        const first = await client.analyzeChannels(decoded.channels.map((c) => c.slice()), decoded.sampleRateHz);
        await new Promise((r) => setTimeout(r, 500));
        const second = await client.analyzeChannels(decoded.channels, decoded.sampleRateHz);
        const same = (a: ArrayLike<number>, b: ArrayLike<number>): boolean =>
          a.length === b.length && Array.prototype.every.call(a, (v: number, i: number) => Object.is(v, b[i]));
        return [first, second].map((r) => same(r.analysis, alone.analysis) && same(r.beatFrames, alone.beatFrames));
      } finally {
        client.dispose();
      }
    }, `${url}__audio-test__/tempo-jump.wav`);
    expect(blocked).toBeGreaterThan(0);
    expect(outcome).toEqual([true, true]);
  } finally {
    stack.splice(stack.findIndex((layer) => layer.handle === block), 1);
  }
  expect(session.problems.list.filter((p) => p.startsWith('pageerror'))).toEqual([]);
});

test('bad files give typed errors with a message in the page, and no page error', async () => {
  const text = await analyzeInPage(session.page, `${url}__audio-test__/not-audio.mp3`);
  expect(text.error).toEqual({ name: 'AudioAnalysisError', code: 'not-audio', userMessage: expect.stringMatching(/is not an audio file/) });
  const corrupt = await analyzeInPage(session.page, `${url}__audio-test__/corrupt.mp3`);
  expect(corrupt.error?.code).toMatch(/corrupt|too-short/);
  expect(corrupt.error?.userMessage).toMatch(/could not be decoded|at least 1 s/);
  expect(session.problems.list.filter((p) => p.startsWith('pageerror'))).toEqual([]);
});

test('cancelling an analysis in the worker rejects it with code "aborted" and the worker stays usable', async () => {
  const outcome = await session.page.evaluate(async (address) => {
    const { AudioAnalyzerClient, decodeInBrowser } = (window as unknown as { audioClient: ClientModule }).audioClient;
    const client = new AudioAnalyzerClient();
    try {
      const decoded = await decodeInBrowser(await (await fetch(address)).arrayBuffer(), 'tempo-jump.wav');
      const controller = new AbortController();
      const copies = decoded.channels.map((c) => c.slice());
      // Cancelled once the worker has the job: the cancel message waits behind it, and the
      // worker reads it at its first yield, mid-analysis. (Cancelling from the first progress
      // message raced the analysis on an idle machine: it could finish before the cancel came.)
      const running = client.analyzeChannels(copies, decoded.sampleRateHz, { signal: controller.signal });
      controller.abort();
      const cancelled = await running.then(() => 'resolved', (e: { code?: string }) => e.code ?? 'no code');
      const after = await client.analyzeChannels(decoded.channels, decoded.sampleRateHz);
      return { cancelled, beatsAfter: after.beatFrames.length };
    } finally {
      client.dispose();
    }
  }, `${url}__audio-test__/tempo-jump.wav`);
  expect(outcome.cancelled).toBe('aborted');
  expect(outcome.beatsAfter).toBeGreaterThan(40);
});
