// SongPlayer on the real Web Audio engine, time stepped explicitly with an
// OfflineAudioContext's suspend(): the audio it schedules and the clock the pose reads
// must agree through play, seek, pause and resume.
import { afterAll, beforeAll, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { openPage, startAppServer, type BrowserSession } from '../helpers/browser.ts';

let server: ViteDevServer;
let session: BrowserSession;

beforeAll(async () => {
  const started = await startAppServer();
  server = started.server;
  session = await openPage(`${started.url}dev/character.html`);
  await session.page.waitForFunction(() => document.getElementById('status')?.textContent === 'ready', undefined, { timeout: 90_000 });
});
afterAll(async () => {
  await session?.close();
  await server?.close();
});

test('the audio heard and the song clock stay in sync through seek, pause and resume', async () => {
  const result = await session.page.evaluate(async () => {
    const { SongPlayer } = window.characterHarness!.modules;
    const rate = 12_800; // 128-frame render quanta of 10 ms: suspend() lands exactly on these times
    const context = new OfflineAudioContext(1, rate * 4, rate);
    const song = context.createBuffer(1, rate * 3, rate);
    // Clicks at song times 1.0 s and 2.0 s.
    song.getChannelData(0)[rate] = 1;
    song.getChannelData(0)[2 * rate] = 1;
    const player = new SongPlayer(context, song);
    const log: [string, number, number][] = [];
    const at = (contextTime: number, action: () => void) => {
      void context.suspend(contextTime).then(() => {
        action();
        log.push([`${contextTime}`, context.currentTime, player.clock.timeSeconds]);
        void context.resume();
      });
    };
    at(0.25, () => { player.seek(0.5); void player.play(); });
    at(0.5, () => undefined); // playing: song time 0.75
    at(1.0, () => player.pause()); // song time 1.25, held
    at(1.5, () => void player.play()); // resumes from 1.25
    at(1.8, () => player.seek(0.2)); // jump back while playing
    at(2.0, () => undefined);
    const rendered = (await context.startRendering()).getChannelData(0);
    const clicks: number[] = [];
    rendered.forEach((v, i) => { if (Math.abs(v) > 0.5) clicks.push(i / rate); });
    return { log, clicks };
  });
  const time = (label: string) => result.log.find(([l]) => l === label)![2];
  expect(time('0.25')).toBeCloseTo(0.5, 6);
  expect(time('0.5')).toBeCloseTo(0.75, 6);
  expect(time('1')).toBeCloseTo(1.25, 6);
  expect(time('1.5')).toBeCloseTo(1.25, 6);
  expect(time('1.8')).toBeCloseTo(0.2, 6);
  expect(time('2')).toBeCloseTo(0.4, 6);
  // Song 1.0 s is heard at context 0.75 (0.25 + 1.0 − 0.5); song 2.0 s would be at 1.5 + 0.75,
  // but the seek back at 1.8 (song 1.55) replays from 0.2: song 1.0 s again at 1.8 + 0.8 = 2.6.
  expect(result.clicks.map((t) => Number(t.toFixed(4)))).toEqual([0.75, 2.6, 3.6]);
  expect(session.problems.list).toEqual([]);
});
