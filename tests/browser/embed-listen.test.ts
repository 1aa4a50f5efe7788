// <dance-anyway listen> from the library build, on a static page under the app's strict
// CSP, with Chromium's fake microphone fed from a WAV of a project song: the Listen button
// shows only with the attribute; pressed, the widget dances to what it hears (tempo shown,
// the dancer moving on the live clock); removing the attribute ends the microphone track
// and the song's own dance is back.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { mkdtemp, mkdir, rm, symlink, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { build } from 'vite';
import { launchChromium, repoRoot, watchPage } from '../helpers/browser.ts';
import { encodeMp3, encodeWav, longSong, projectSong, renderSong } from '../../scripts/songs/index.ts';
import { serveWithCsp, type CspServer } from '../helpers/csp-server.ts';
import { largestJointMoveMetres, waitForWidgetPose } from './embed-page-probes.ts';
import { keepOpenedStreams, waitForTracksEnded } from './microphone-probes.ts';

let workDir = '';
let server: CspServer;
let browser: Awaited<ReturnType<typeof launchChromium>>;

const PAGE = [
  '<!doctype html><html lang="en"><head><meta charset="utf-8"><title>listen test</title><link rel="icon" href="data:,">',
  '<link rel="stylesheet" href="/site/page.css"></head><body>',
  '<dance-anyway id="live" src="/site/song.mp3" listen></dance-anyway>',
  '<dance-anyway id="plain" src="/site/song.mp3"></dance-anyway>',
  '<script type="module" src="/lib/dance-anyway.js"></script>',
  '</body></html>',
].join('\n');

beforeAll(async () => {
  workDir = await mkdtemp(path.join(tmpdir(), 'embed-listen-'));
  const siteDir = path.join(workDir, 'site');
  await mkdir(siteDir, { recursive: true });
  await build({ configFile: path.join(repoRoot, 'vite.lib.config.ts'), build: { outDir: path.join(workDir, 'lib'), emptyOutDir: true }, logLevel: 'warn' });
  const song = renderSong(longSong(6, { bpm: 100, seed: 4 }));
  await writeFile(path.join(siteDir, 'song.mp3'), await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 128 }));
  await writeFile(path.join(siteDir, 'page.css'), 'dance-anyway { display: block; width: 320px; height: 240px; }');
  await writeFile(path.join(siteDir, 'index.html'), PAGE);
  await symlink(path.join(repoRoot, 'public/models'), path.join(workDir, 'models'));
  // What the microphone hears: the groove song (the file loops).
  const heard = renderSong({ ...projectSong('groove-120'), durationSeconds: 30, sampleRateHz: 44100, channelCount: 1 });
  const wav = path.join(workDir, 'room.wav');
  await writeFile(wav, encodeWav(heard.channels, 44100));
  server = await serveWithCsp(workDir);
  browser = await launchChromium({ extraArgs: ['--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream', `--use-file-for-fake-audio-capture=${wav}`] });
}, 240_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
  if (workDir) await rm(workDir, { recursive: true, force: true });
});

type ListeningWidget = HTMLElement & { listening: boolean };

describe('<dance-anyway listen>', () => {
  it('offers Listen only with the attribute, dances to the microphone, and stops (track ended) when the attribute goes', async () => {
    const context = await browser.newContext({ viewport: { width: 800, height: 700 } });
    const page = await context.newPage();
    const problems = watchPage(page);
    try {
      await page.goto(new URL('/site/index.html', server.url).href);
      await keepOpenedStreams(page);
      // Off by default: the plain widget has no Listen button on show.
      await page.locator('#live .listen').waitFor({ state: 'visible', timeout: 60_000 });
      expect(await page.locator('#plain .listen').isVisible()).toBe(false);

      await page.locator('#live .listen').click();
      await page.waitForFunction(() => (document.getElementById('live') as ListeningWidget).listening, undefined, { timeout: 240_000 });
      // The readout (inside the shadow root) reaches the beat, with the song's tempo.
      const readout = page.locator('#live .live-readout');
      await page.waitForFunction(() => {
        const el = document.getElementById('live')?.shadowRoot?.querySelector<HTMLElement>('.live-readout');
        return el?.dataset.mode === 'dancing' && el.dataset.dancingSince !== undefined;
      }, undefined, { timeout: 60_000, polling: 200 });
      const tempo = Number(await readout.getAttribute('data-tempo-bpm'));
      expect(Math.abs(tempo - 120) / 120).toBeLessThan(0.03);
      expect(await readout.textContent()).toMatch(/^Live: 12\d BPM$/);
      // The dancer moves on the live clock.
      const since = Number(await readout.getAttribute('data-dancing-since'));
      const a = await waitForWidgetPose(page, 'live', since + 0.5);
      const b = await waitForWidgetPose(page, 'live', a.timeSeconds + 1);
      expect(largestJointMoveMetres(a, b)).toBeGreaterThan(0.05);

      await page.evaluate(() => document.getElementById('live')!.removeAttribute('listen'));
      await page.waitForFunction(() => !(document.getElementById('live') as ListeningWidget).listening, undefined, { timeout: 10_000 });
      await waitForTracksEnded(page);
      expect(await page.locator('#live .listen').isVisible()).toBe(false);
      // The song's own dance is back and plays.
      await page.evaluate(() => (document.getElementById('live') as HTMLElement & { play(): Promise<void> }).play());
      await waitForWidgetPose(page, 'live', 1, 60_000);
      expect(problems.list).toEqual([]);
    } finally {
      await context.close();
    }
  }, 600_000);
});
