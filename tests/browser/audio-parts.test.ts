// An MP3 decoded in parts by headless Chromium (decode-browser.ts decodePartsInBrowser,
// mp3-parts.ts) gives the samples decodeAudioData gives for the whole file, bit for bit,
// and the analysis done while it decodes equals the analysis of the whole decode; a part
// that does not join up is caught and the file is decoded whole.
import type { ViteDevServer } from 'vite';
import { afterAll, beforeAll, expect, test } from 'vitest';
import { longSong, renderSong } from '../../scripts/songs/index.ts';
import { encodeMp3, type Mp3Options } from '../../scripts/songs/lossy.ts';
import { openPage, startAppServer, type BrowserSession } from '../helpers/browser.ts';

type ClientModule = typeof import('../../web/audio/client.ts');
type DecodeModule = typeof import('../../web/audio/decode-browser.ts');

interface Fixture {
  readonly name: string;
  readonly rateHz: number;
  readonly channels: 1 | 2;
  readonly encoding: Mp3Options;
}

/** MPEG-1 and MPEG-2 (576-sample frames), CBR and VBR, mono and stereo, a bit reservoir deeper than a frame. */
const FIXTURES: readonly Fixture[] = [
  { name: 'cbr-48k-stereo.mp3', rateHz: 48_000, channels: 2, encoding: { bitrateKbps: 192 } },
  { name: 'vbr-44k-mono.mp3', rateHz: 44_100, channels: 1, encoding: { vbrQuality: 4 } },
  { name: 'cbr-22k-stereo.mp3', rateHz: 22_050, channels: 2, encoding: { bitrateKbps: 64 } },
  { name: 'cbr-32k-stereo-low.mp3', rateHz: 32_000, channels: 2, encoding: { bitrateKbps: 96 } },
];
const SECONDS = 40;

let server: ViteDevServer;
let url: string;
let session: BrowserSession;
const files = new Map<string, Buffer>();

beforeAll(async () => {
  for (const fixture of FIXTURES) {
    const song = renderSong(longSong(SECONDS, { sampleRateHz: fixture.rateHz, channelCount: fixture.channels }));
    files.set(fixture.name, Buffer.from(await encodeMp3(song.channels, song.sampleRateHz, fixture.encoding)));
  }
  ({ server, url } = await startAppServer());
  session = await openPage(url);
  await session.page.route('**/__parts-test__/**', (route) => {
    const body = files.get(route.request().url().split('/').pop() ?? '');
    return body ? route.fulfill({ status: 200, contentType: 'audio/mpeg', body }) : route.fulfill({ status: 404, body: 'no such fixture' });
  });
  await session.page.addScriptTag({ type: 'module', content: "import * as client from '/audio/client.ts'; import * as decode from '/audio/decode-browser.ts'; window.audioClient = client; window.audioDecode = decode;" });
  await session.page.waitForFunction(() => 'audioClient' in window && 'audioDecode' in window);
}, 240_000);

afterAll(async () => {
  await session?.close();
  await server?.close();
});

interface PartsResult {
  parts: number;
  totalSamples: number;
  wholeLength: number;
  channels: number;
  /** Samples (all channels) where the parts' decode differs from the whole file's. */
  differing: number;
  gaps: number;
  warnings: string[] | null;
  wholeWarnings: string[];
  /** With every later part's warm-up a frame short (misaligned): null expected. */
  misaligned: string[] | null | 'no parts';
}

function decodeBothWays(name: string): Promise<PartsResult> {
  return session.page.evaluate(async (address) => {
    const decode = (window as unknown as { audioDecode: DecodeModule }).audioDecode;
    const bytes = await (await fetch(address)).arrayBuffer();
    const inspected = decode.inspectForDecode(bytes, 'song.mp3');
    const plan = inspected.parts;
    const whole = await decode.decodeInBrowser(bytes, 'song.mp3', inspected);
    const wholeLength = whole.channels[0].length;
    if (!plan) return { parts: 0, totalSamples: 0, wholeLength, channels: whole.channels.length, differing: -1, gaps: -1, warnings: null, wholeWarnings: whole.warnings, misaligned: 'no parts' as const };
    const joined = Array.from({ length: plan.channelCount }, () => new Float32Array(plan.totalSamples));
    let next = 0;
    let gaps = 0;
    const warnings = await decode.decodePartsInBrowser(bytes, 'song.mp3', inspected, (pieces, offset) => {
      if (offset !== next) gaps++;
      pieces.forEach((piece, c) => joined[c].set(piece, offset));
      next = offset + pieces[0].length;
    });
    let differing = 0;
    for (let c = 0; c < joined.length; c++) {
      const a = joined[c];
      const b = whole.channels[c];
      for (let i = 0; i < Math.min(a.length, b.length); i++) if (!Object.is(a[i], b[i])) differing++;
    }
    const frame = plan.sampleRateHz >= 32000 ? 1152 : 576;
    const shifted = { ...inspected, parts: { ...plan, parts: plan.parts.map((p, k) => (k === 0 ? p : { ...p, warmUpSamples: p.warmUpSamples - frame })) } };
    const misaligned = await decode.decodePartsInBrowser(bytes, 'song.mp3', shifted, () => undefined);
    return { parts: plan.parts.length, totalSamples: plan.totalSamples, wholeLength, channels: plan.channelCount, differing, gaps, warnings, wholeWarnings: whole.warnings, misaligned };
  }, `${url}__parts-test__/${name}`);
}

for (const fixture of FIXTURES) {
  test(`${fixture.name}: decoded in parts, the samples of the whole file's decode, bit for bit`, async () => {
    const r = await decodeBothWays(fixture.name);
    expect(r.parts, 'parts').toBeGreaterThanOrEqual(2);
    expect(r.channels).toBe(fixture.channels);
    // The tag's length is the decoder's, which is the encoder's input.
    expect(r.totalSamples).toBe(r.wholeLength);
    expect(r.wholeLength).toBe(SECONDS * fixture.rateHz);
    expect(r.gaps).toBe(0);
    expect(r.differing).toBe(0);
    expect(r.warnings).toEqual(r.wholeWarnings);
    expect(r.misaligned, 'a warm-up a frame short is caught').toBeNull();
  }, 120_000);
}

test('the analysis done while an MP3 decodes equals the analysis of its whole decode', async () => {
  const r = await session.page.evaluate(async (address) => {
    const { AudioAnalyzerClient } = (window as unknown as { audioClient: ClientModule }).audioClient;
    const decode = (window as unknown as { audioDecode: DecodeModule }).audioDecode;
    const bytes = await (await fetch(address)).arrayBuffer();
    const out: Record<string, { analysis: number[]; motion: number[]; beats: number[]; tempo: number; warnings: string[] }> = {};
    for (const oneWorker of [false, true]) {
      const client = new AudioAnalyzerClient({ oneWorker });
      try {
        const streamed = await client.analyzeWhileDecoding(bytes, 'song.mp3', decode.inspectForDecode(bytes, 'song.mp3'), () => undefined);
        if (!streamed) throw new Error('not decoded in parts');
        const a = await streamed.analysis;
        const whole = await decode.decodeInBrowser(bytes, 'song.mp3');
        const b = await client.analyzeChannels(whole.channels, whole.sampleRateHz, {}, whole.warnings);
        for (const [key, r] of [[`streamed-${oneWorker}`, a], [`whole-${oneWorker}`, b]] as const) {
          out[key] = { analysis: Array.from(r.analysis), motion: Array.from(r.motion), beats: Array.from(r.beatFrames), tempo: r.tempoBpm, warnings: r.warnings };
        }
      } finally {
        client.dispose();
      }
    }
    return out;
  }, `${url}__parts-test__/cbr-48k-stereo.mp3`);
  for (const oneWorker of [false, true]) {
    const streamed = r[`streamed-${oneWorker}`];
    const whole = r[`whole-${oneWorker}`];
    expect(streamed.beats.length).toBeGreaterThan(40);
    expect(streamed.beats).toEqual(whole.beats);
    expect(streamed.tempo).toBe(whole.tempo);
    expect(streamed.analysis).toEqual(whole.analysis);
    expect(streamed.motion).toEqual(whole.motion);
    expect(streamed.warnings).toEqual(whole.warnings);
  }
  expect(session.problems.list).toEqual([]);
}, 180_000);

test('an MP3 without a gapless tag is decoded whole, as before', async () => {
  const tagged = files.get('cbr-48k-stereo.mp3')!;
  // The tag frame removed: the raw frames LAME writes.
  const frameBytes = Math.floor((144 * 192_000) / 48_000);
  files.set('untagged.mp3', tagged.subarray(frameBytes));
  const r = await session.page.evaluate(async (address) => {
    const { AudioAnalyzerClient } = (window as unknown as { audioClient: ClientModule }).audioClient;
    const decode = (window as unknown as { audioDecode: DecodeModule }).audioDecode;
    const bytes = await (await fetch(address)).arrayBuffer();
    const client = new AudioAnalyzerClient();
    try {
      const parts = decode.inspectForDecode(bytes, 'untagged.mp3').parts;
      const result = await client.analyzeFile(bytes, 'untagged.mp3');
      return { parts, beats: result.beatFrames.length, duration: result.durationSeconds };
    } finally {
      client.dispose();
    }
  }, `${url}__parts-test__/untagged.mp3`);
  expect(r.parts).toBeNull();
  expect(r.beats).toBeGreaterThan(40);
  // Without the tag the decoder keeps its delay and padding: a little longer than the input.
  expect(r.duration).toBeGreaterThan(SECONDS);
  expect(r.duration).toBeLessThan(SECONDS + 0.1);
}, 120_000);
