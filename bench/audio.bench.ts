// Audio analysis of a 3-minute song (44.1 kHz stereo), in × real time: under Node, in
// headless Chromium's analysis worker, and librosa (resample + MFCC + chroma CENS +
// beat_track) on the same samples in the same run. Goal: ≥ 200× real time, faster than librosa.
import { spawn, type ChildProcessWithoutNullStreams } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { createInterface, type Interface } from 'node:readline';
import type { ViteDevServer } from 'vite';
import { benchCase } from './harness.ts';
import { venvPython } from './python-env.ts';
import { analyzeSamples } from '../web/audio/analyze.ts';
import { analyzeFile } from '../web/audio/analyze-file.ts';
import { encodeMp3, encodeWav, longSong, renderSong, type RenderedSong } from '../scripts/songs/index.ts';
import { openPage, repoRoot, startAppServer, type BrowserSession } from '../tests/helpers/browser.ts';

type ClientModule = typeof import('../web/audio/client.ts');

const SONG_SECONDS = 180;
let cached: { song: RenderedSong; dir: string; wav: string; mp3: string } | null = null;

/** The song, rendered once for all cases, with WAV and MP3 copies in a temp folder. */
async function fixture(): Promise<{ song: RenderedSong; dir: string; wav: string; mp3: string }> {
  if (cached) return cached;
  const song = renderSong(longSong(SONG_SECONDS));
  const dir = mkdtempSync(path.join(tmpdir(), 'audio-bench-'));
  const wav = path.join(dir, 'song.wav');
  const mp3 = path.join(dir, 'song.mp3');
  writeFileSync(wav, encodeWav(song.channels, song.sampleRateHz));
  writeFileSync(mp3, await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 192 }));
  process.once('exit', () => rmSync(dir, { recursive: true, force: true }));
  cached = { song, dir, wav, mp3 };
  return cached;
}

interface BrowserState {
  server: ViteDevServer;
  session: BrowserSession;
}

interface LibrosaState {
  child: ChildProcessWithoutNullStreams;
  lines: Interface;
  next: () => Promise<string>;
}

function lineReader(lines: Interface): () => Promise<string> {
  const queue: string[] = [];
  const waiting: ((line: string) => void)[] = [];
  lines.on('line', (line) => {
    const w = waiting.shift();
    if (w) w(line);
    else queue.push(line);
  });
  return () => {
    const line = queue.shift();
    return line !== undefined ? Promise.resolve(line) : new Promise((resolve) => waiting.push(resolve));
  };
}

/** The analysis in Chromium: the analysis worker with its feature worker (the app's way), or alone. */
function chromiumCase(name: string, oneWorker: boolean, baseline: string): ReturnType<typeof benchCase> {
  return benchCase({
    name,
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 5,
    baseline,
    setup: async (): Promise<BrowserState> => {
      const { wav } = await fixture();
      const { server, url } = await startAppServer();
      // The client alone (web/audio/harness.html): the app's render loop would share the CPU.
      const session = await openPage(new URL('audio/harness.html', url).href);
      const { readFileSync } = await import('node:fs');
      const bytes = readFileSync(wav);
      await session.page.route('**/__audio-bench__/song.wav', (route) => route.fulfill({ status: 200, contentType: 'audio/wav', body: bytes }));
      await session.page.waitForFunction(() => 'audioClient' in window);
      // Decode once; each run sends fresh copies of the channels to one long-lived worker.
      await session.page.evaluate(async (alone) => {
        const w = window as unknown as { audioClient: ClientModule; bench: unknown };
        const { AudioAnalyzerClient, decodeInBrowser } = w.audioClient;
        const decoded = await decodeInBrowser(await (await fetch('/__audio-bench__/song.wav')).arrayBuffer(), 'song.wav');
        w.bench = { client: new AudioAnalyzerClient({ oneWorker: alone }), decoded };
      }, oneWorker);
      return { server, session };
    },
    run: (state: BrowserState) =>
      state.session.page.evaluate(async () => {
        type Decoded = { channels: Float32Array[]; sampleRateHz: number };
        const { client, decoded } = (window as unknown as { bench: { client: InstanceType<ClientModule['AudioAnalyzerClient']>; decoded: Decoded } }).bench;
        const result = await client.analyzeChannels(decoded.channels.map((c) => c.slice()), decoded.sampleRateHz);
        return result.beatFrames.length;
      }),
    teardown: async (state: BrowserState) => {
      await state.session.close();
      await state.server.close();
    },
  });
}

export const cases = [
  benchCase({
    name: 'librosa: resample + MFCC + chroma CENS + beat_track, 3-min song',
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 3,
    warmup: 0,
    setup: async (): Promise<LibrosaState> => {
      const { wav } = await fixture();
      const child = spawn(venvPython(), [path.join(repoRoot, 'bench/audio_librosa.py'), wav]);
      const lines = createInterface({ input: child.stdout });
      const next = lineReader(lines);
      const ready = await next();
      if (ready !== 'ready') throw new Error(`librosa benchmark did not start: ${ready}`);
      return { child, lines, next };
    },
    run: async (state: LibrosaState) => {
      state.child.stdin.write('run\n');
      const line = await state.next();
      if (!line.startsWith('done')) throw new Error(`librosa benchmark: ${line}`);
    },
    teardown: (state: LibrosaState) => {
      state.child.stdin.end();
      state.lines.close();
      state.child.kill();
    },
  }),
  benchCase({
    name: 'Node: analyzeSamples (resample, MFCC+Δ+ΔΔ, CENS, onset, tempo, beats, pooling), 3-min song',
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 5,
    baseline: 'librosa: resample + MFCC + chroma CENS + beat_track, 3-min song',
    setup: async () => (await fixture()).song,
    run: (song: RenderedSong) => analyzeSamples(song.channels, song.sampleRateHz),
  }),
  benchCase({
    name: 'Node: analyzeFile (MP3 decode + analysis), 3-min song',
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 3,
    setup: async () => (await fixture()).mp3,
    run: (file: string) => analyzeFile(file),
  }),
  chromiumCase('Chromium: analysis worker alone on decoded samples, 3-min song', true, 'librosa: resample + MFCC + chroma CENS + beat_track, 3-min song'),
  // The app's way: resampling and features side by side in two workers.
  chromiumCase('Chromium: analysis + feature worker on decoded samples, 3-min song', false, 'Chromium: analysis worker alone on decoded samples, 3-min song'),
];
