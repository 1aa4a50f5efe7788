// The committed songs decode in Chromium (decodeAudioData, as the app does) to the very
// signal and length the beat files describe: the MP3s' gapless tag is honoured there too.
import decode from 'audio-decode';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import type { ViteDevServer } from 'vite';
import { afterAll, beforeAll, expect, test } from 'vitest';
import { parseBeatsFile, PROJECT_SONGS } from '../../scripts/songs/index.ts';
import { bestLag, snrDb } from '../unit/songs/signal.ts';
import { openPage, repoRoot, startAppServer } from '../helpers/browser.ts';

let server: ViteDevServer;
let url: string;

beforeAll(async () => {
  ({ server, url } = await startAppServer());
});
afterAll(async () => {
  await server?.close();
});

interface BrowserDecoded {
  sampleRateHz: number;
  channelCount: number;
  frames: number;
  /** Channel 0, samples [start, start + count). */
  excerpt: number[];
}

test('every song decodes in Chromium to its listed duration, unshifted, matching the Node decoder', async () => {
  const session = await openPage(url);
  try {
    for (const { name } of PROJECT_SONGS) {
      const beats = parseBeatsFile(
        JSON.parse(readFileSync(path.join(repoRoot, 'public/songs', `${name}.beats.json`), 'utf8')),
        `${name}.beats.json`,
      );
      const start = 22050;
      const count = 88200;
      const decoded = await session.page.evaluate(
        async ({ file, start, count, rate }): Promise<BrowserDecoded> => {
          const response = await fetch(`/songs/${file}`);
          const context = new OfflineAudioContext(2, 1, rate);
          const buffer = await context.decodeAudioData(await response.arrayBuffer());
          return {
            sampleRateHz: buffer.sampleRate,
            channelCount: buffer.numberOfChannels,
            frames: buffer.length,
            excerpt: Array.from(buffer.getChannelData(0).subarray(start, start + count)),
          };
        },
        { file: beats.audioFile, start, count, rate: beats.sampleRateHz },
      );
      expect(decoded.sampleRateHz).toBe(44100);
      expect(decoded.channelCount).toBe(2);
      expect(decoded.frames, `${name}: Chromium's length`).toBe(Math.round(beats.durationSeconds * beats.sampleRateHz));
      const node = await decode(new Uint8Array(readFileSync(path.join(repoRoot, 'public/songs', beats.audioFile))));
      const reference = node.channelData[0].subarray(start, start + count);
      const browser = Float32Array.from(decoded.excerpt);
      expect(bestLag(reference, browser, 1200, 1200, count - 2400), `${name}: Chromium vs Node decoder offset`).toBe(0);
      expect(snrDb(reference, browser)).toBeGreaterThan(30);
    }
    expect(session.problems.list).toEqual([]);
  } finally {
    await session.close();
  }
});
