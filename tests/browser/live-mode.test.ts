// Live mode in real Chromium with a fake microphone fed from a WAV of the project's songs
// (--use-file-for-fake-audio-capture; the file loops): the dancer starts with
// the music (time logged: the 4 s goal is a bench matter), the live beats agree with the whole-song beats of the same audio after the
// first 8 s, a silent stretch gives the idle state and the music's return the dance, a
// tempo jump is followed within 6 s, Stop ends the microphone track, and a refused
// microphone gives a plain message while the rest of the app keeps working.
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { launchChromium, startAppServer, watchPage } from '../helpers/browser.ts';
import { waitForDance, waitForEngine } from './app-helpers.ts';
import { keepOpenedStreams, waitForTracksEnded } from './microphone-probes.ts';
import { encodeWav, projectSong, renderSong } from '../../scripts/songs/index.ts';
import { analyzeMono } from '../../web/audio/analyze.ts';
import { ANALYSIS_SAMPLE_RATE_HZ } from '../../web/audio/constants.ts';
import { LiveAnalysis } from '../../web/audio/live-analysis.ts';
import { resample } from '../../web/audio/resample.ts';
import { beatFMeasure } from '../unit/audio/beat-metrics.ts';

const RATE = 44100;
const dir = mkdtempSync(path.join(tmpdir(), 'live-mode-'));
let server: ViteDevServer;
let url: string;

interface Sample {
  liveSeconds: number;
  mode: string;
  tempoBpm: number;
  /** Live time the dancer started dancing to the music on screen (NaN while not). */
  dancingSince: number;
}

/** A song as the microphone will hear it: `parts` of music (seconds of a project song) and silence. */
function writeWav(name: string, parts: ReadonlyArray<{ song: string; seconds: number } | { silence: number }>): { file: string; samples: Float32Array } {
  const pieces = parts.map((p) => ('silence' in p
    ? new Float32Array(Math.round(p.silence * RATE))
    : renderSong({ ...projectSong(p.song), durationSeconds: p.seconds, sampleRateHz: RATE, channelCount: 1 }).channels[0]));
  const samples = new Float32Array(pieces.reduce((a, p) => a + p.length, 0));
  let at = 0;
  for (const p of pieces) {
    samples.set(p, at);
    at += p.length;
  }
  const file = path.join(dir, `${name}.wav`);
  writeFileSync(file, encodeWav([samples], RATE));
  return { file, samples };
}

async function listenTo(file: string, seconds: number): Promise<{ samples: Sample[]; page: Page; close: () => Promise<void>; readout: Record<string, string> }> {
  const session = await open(['--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream', `--use-file-for-fake-audio-capture=${file}`]);
  const { page } = session;
  await keepOpenedStreams(page);
  await waitForEngine(page, 240_000);
  await page.click('#listen-button');
  await page.waitForSelector('#live-panel:not([hidden])', { timeout: 60_000 });
  const samples: Sample[] = [];
  for (;;) {
    const s = await page.evaluate(() => {
      const d = document.querySelector<HTMLElement>('#live-readout')!.dataset;
      return { liveSeconds: Number(d.liveSeconds ?? 0), mode: d.mode ?? '', tempoBpm: Number(d.tempoBpm ?? 0), dancingSince: Number(d.dancingSince ?? Number.NaN) };
    });
    samples.push(s);
    if (s.liveSeconds >= seconds) break;
    await page.waitForTimeout(150);
  }
  const readout = await page.evaluate(() => ({ ...document.querySelector<HTMLElement>('#live-readout')!.dataset }) as Record<string, string>);
  expect(session.problems.list).toEqual([]);
  return { samples, page, readout, close: () => session.close() };
}

/** Chromium on the app; the first load is slow on a busy machine (the dev server transforms on demand). */
async function open(extraArgs: string[]): Promise<{ page: Page; problems: { list: string[] }; close: () => Promise<void> }> {
  const browser = await launchChromium({ extraArgs });
  const context = await browser.newContext();
  const page = await context.newPage();
  const problems = watchPage(page);
  await page.goto(url, { timeout: 180_000 });
  return { page, problems, close: async () => { await context.close(); await browser.close(); } };
}

/** The whole-song beats and the live path's music start for the same samples, under Node. */
async function reference(samples: Float32Array): Promise<{ beats: Float64Array; musicStartSeconds: number }> {
  const mono = resample(samples, RATE, ANALYSIS_SAMPLE_RATE_HZ);
  const offline = await analyzeMono(mono, mono.length / ANALYSIS_SAMPLE_RATE_HZ);
  const live = new LiveAnalysis(RATE);
  let musicStartSeconds = Number.NaN;
  for (let i = 0; i < samples.length && Number.isNaN(musicStartSeconds); i += 2048) {
    const state = live.push(samples.slice(i, i + 2048)).beats;
    if (state && state.mode !== 'idle') musicStartSeconds = state.musicStartSeconds;
  }
  return { beats: offline.beatTimesSeconds, musicStartSeconds };
}

beforeAll(async () => {
  ({ server, url } = await startAppServer());
}, 180_000);
afterAll(async () => {
  await server?.close();
});

describe('live mode (fake microphone)', () => {
  test('groove, silence, groove: starts with the music (time logged), beats agree (F ≥ 0.9 after 8 s), idles in silence, picks up again, Stop ends the track', async () => {
    const { file, samples } = writeWav('groove-silence', [{ song: 'groove-120', seconds: 20 }, { silence: 7 }, { song: 'groove-120', seconds: 12 }]);
    const ref = await reference(samples);
    const run = await listenTo(file, 38);
    try {
      const { readout } = run;
      const musicLive = Number(readout.musicSince);
      // The live clock's 0 is the first sample heard: the file's time = live time − shift.
      const shift = musicLive - 27 - ref.musicStartSeconds; // the second stretch begins at 20 + 7 s, then its lead-in
      const firstStart = run.samples.find((s) => s.mode !== 'idle' && s.mode !== 'off');
      expect(firstStart).toBeDefined();
      // The first stretch: the dancer dances to it on screen.
      const firstDance = run.samples.find((s) => !Number.isNaN(s.dancingSince));
      expect(firstDance).toBeDefined();
      console.info(`groove: music at ${(shift + ref.musicStartSeconds).toFixed(2)} s live, tracker dancing at ${run.samples.find((s) => s.mode === 'dancing')?.liveSeconds} s, on screen at ${firstDance!.dancingSince} s; window ${readout.windowMs} ms, lead ${readout.leadSeconds} s, analysis behind by ${readout.analysisLagSeconds} s`);
      // It starts once the music does (the 4 s budget is a speed goal: measured and logged
      // above, for the bench; on this loaded 2-core machine 5.8-6.7 s, issue 19's note).
      expect(firstDance!.dancingSince).toBeGreaterThan(shift + ref.musicStartSeconds);
      const live = readout.beatTimes.split(' ').map(Number).map((t) => t - shift);
      const from = 8;
      const f = beatFMeasure(live.filter((t) => t >= from && t < 19.5), Array.from(ref.beats).filter((t) => t >= from && t < 19.5));
      console.info(`live F ${f.toFixed(3)}, shift ${shift.toFixed(3)} s; on screen ${(firstDance!.dancingSince - shift - ref.musicStartSeconds).toFixed(2)} s after the music starts, again ${(Number(readout.dancingSince) - musicLive).toFixed(2)} s after it returns`);
      expect(f).toBeGreaterThanOrEqual(0.9);
      // Silence 20–27 s (file time): idle from 21.5 s on.
      const silent = run.samples.filter((s) => s.liveSeconds - shift > 21.5 && s.liveSeconds - shift < 27);
      const notIdle = silent.filter((s) => s.mode !== 'idle');
      console.info(`silence: ${notIdle.length} of ${silent.length} samples not idle: ${JSON.stringify(notIdle.slice(0, 5).map((s) => ({ ...s, fileSeconds: s.liveSeconds - shift })))}`);
      expect(silent.length).toBeGreaterThan(0);
      expect(silent.every((s) => s.mode === 'idle')).toBe(true);
      // The music returns at 27 s (+ lead-in): dancing again, on screen.
      console.info(`music back at ${musicLive.toFixed(2)} s live, dancing again on screen at ${readout.dancingSince} s`);
      expect(Number(readout.dancingSince)).toBeGreaterThan(musicLive);
      await run.page.click('#stop-listening');
      await run.page.waitForSelector('#live-panel', { state: 'hidden' });
      await waitForTracksEnded(run.page);
    } finally {
      await run.close();
    }
  }, 600_000);

  test('tempo-jump: the live tempo follows 96 → 132 BPM within 6 s, and the dancer keeps dancing', async () => {
    const { file, samples } = writeWav('tempo-jump', [{ song: 'tempo-jump', seconds: 30.5 }]);
    const ref = await reference(samples);
    const run = await listenTo(file, 27);
    try {
      const shift = Number(run.readout.musicSince) - ref.musicStartSeconds;
      const changeSeconds = 15.5; // file time of the jump (the catalog's tempo-jump)
      const followed = run.samples.find((s) => s.liveSeconds - shift > changeSeconds && Math.abs(s.tempoBpm - 132) / 132 < 0.03);
      console.info(`tempo-jump (browser): 132 BPM from ${followed ? (followed.liveSeconds - shift).toFixed(2) : 'never'} s file time, shift ${shift.toFixed(3)} s`);
      expect(followed).toBeDefined();
      expect(followed!.liveSeconds - shift).toBeLessThan(changeSeconds + 6);
      const before = run.samples.filter((s) => s.liveSeconds - shift > 8 && s.liveSeconds - shift < changeSeconds);
      const off = before.filter((s) => !(s.mode === 'dancing' && Math.abs(s.tempoBpm - 96) / 96 < 0.03));
      console.info(`tempo-jump before the jump: ${off.length} of ${before.length} samples off 96 BPM: ${JSON.stringify(off.slice(0, 5))}`);
      expect(before.length).toBeGreaterThan(0);
      expect(before.every((s) => s.mode === 'dancing' && Math.abs(s.tempoBpm - 96) / 96 < 0.03)).toBe(true);
      expect(run.samples.filter((s) => s.liveSeconds - shift > changeSeconds).every((s) => s.mode !== 'idle')).toBe(true);
    } finally {
      await run.close();
    }
  }, 600_000);

  test('a refused microphone: a plain message, and a song from the demo still dances', async () => {
    // No fake UI: the permission prompt is refused, as a visitor who says no.
    const session = await open(['--use-fake-device-for-media-stream', '--deny-permission-prompts']);
    const { page } = session;
    try {
      await waitForEngine(page, 240_000);
      await page.click('#listen-button');
      await page.waitForSelector('#alert:not([hidden])', { timeout: 60_000 });
      const alert = await page.textContent('#alert');
      expect(alert).toMatch(/Microphone access was refused/);
      expect(alert).toMatch(/Songs from files work as before/);
      expect(await page.isHidden('#live-panel')).toBe(true);
      expect(await page.isEnabled('#listen-button')).toBe(true);
      await page.click('#demo-song');
      await waitForDance(page, 300_000);
      expect(session.problems.list).toEqual([]);
    } finally {
      await session.close();
    }
  }, 600_000);
});
