// Fuzzing the whole Node audio path with real decoders: small WAV, FLAC, MP3 and Ogg
// files with bytes overwritten and ends cut, random bytes under each audio name (bare or
// behind a real header), real songs with a damaged middle, and sample arrays of any
// float32 values. decode + analyse either succeeds with finite features or throws
// AudioAnalysisError; random bytes are never analysed as a song; each run ends in time.
import fc from 'fast-check';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { analyzeFile } from '../../../web/audio/analyze-file.ts';
import { analyzeSamples } from '../../../web/audio/analyze.ts';
import { AudioAnalysisError } from '../../../web/audio/errors.ts';
import { burstWarnings, silenceDecoderBursts } from '../../../web/audio/decode-judge.ts';
import { encodeFlac, encodeMp3, encodeOggVorbis, encodeWav, projectSong, renderSong } from '../../../scripts/songs/index.ts';
import { MP4_FTYP, damagedMiddle, noiseBytes, within } from '../../helpers/bad-inputs.ts';

let dir = '';
const files: { ext: string; bytes: Uint8Array }[] = [];
/** 8 s songs (long enough to keep a tempo with a fifth damaged). */
const songs: { ext: string; bytes: Uint8Array }[] = [];
/** A real file's header of each kind: the first bytes before any audio of its own. */
const HEADER_BYTES: Record<string, number> = { mp3: 4, ogg: 3500, flac: 42, wav: 44, m4a: 0 };

beforeAll(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'fuzz-decode-'));
  const song = renderSong({ ...projectSong('groove-120'), durationSeconds: 2, sampleRateHz: 22050, channelCount: 1 });
  files.push({ ext: 'wav', bytes: encodeWav(song.channels, 22050) });
  files.push({ ext: 'flac', bytes: encodeFlac(song.channels, 22050) });
  files.push({ ext: 'mp3', bytes: await encodeMp3(song.channels, 22050, { bitrateKbps: 64 }) });
  files.push({ ext: 'ogg', bytes: await encodeOggVorbis(song.channels, 22050) });
  const longer = renderSong({ ...projectSong('groove-120'), durationSeconds: 8, sampleRateHz: 22050, channelCount: 1 });
  songs.push({ ext: 'mp3', bytes: await encodeMp3(longer.channels, 22050, { bitrateKbps: 64 }) });
  songs.push({ ext: 'ogg', bytes: await encodeOggVorbis(longer.channels, 22050) });
  songs.push({ ext: 'flac', bytes: encodeFlac(longer.channels, 22050) });
}, 60_000);
afterAll(() => rmSync(dir, { recursive: true, force: true }));

async function expectTypedOrFinite(run: () => Promise<{ motion: Float32Array }>, what: string): Promise<void> {
  const outcome = await within(run(), 10_000, what).then((result) => result, (error: unknown) => error);
  if (outcome instanceof AudioAnalysisError) return;
  if (outcome instanceof Error) throw new Error(`${what}: untyped error ${outcome.name}: ${outcome.message}`, { cause: outcome });
  expect((outcome as { motion: Float32Array }).motion.every(Number.isFinite), `${what}: finite features`).toBe(true);
}

describe('the Node audio path (fuzzed)', () => {
  it('damaged small files decode and analyse, or fail with AudioAnalysisError', async () => {
    let n = 0;
    await fc.assert(
      fc.asyncProperty(
        fc.nat(files.length - 1),
        fc.array(fc.tuple(fc.nat(), fc.integer({ min: 0, max: 255 })), { maxLength: 16 }),
        fc.double({ min: 0.02, max: 1, noNaN: true }),
        async (which, edits, keep) => {
          const { ext, bytes } = files[which];
          const out = bytes.slice(0, Math.max(1, Math.floor(bytes.length * keep)));
          // Most edits near the start, where the headers are.
          for (const [at, value] of edits) out[at % Math.min(out.length, 512)] = value;
          const file = path.join(dir, `fuzz-${n++}.${ext}`);
          writeFileSync(file, out);
          await expectTypedOrFinite(() => analyzeFile(file), file);
        },
      ),
      { numRuns: 40 },
    );
  }, 120_000);

  it('random bytes under every audio name, bare or behind a real header, are refused (WAV: analysed as the PCM noise they are)', async () => {
    let n = 0;
    await fc.assert(
      fc.asyncProperty(
        fc.constantFrom('mp3', 'ogg', 'wav', 'flac', 'm4a'),
        fc.boolean(),
        fc.integer({ min: 1000, max: 120_000 }),
        fc.nat(),
        async (ext, withHeader, length, seed) => {
          const bytes = noiseBytes(length, seed);
          const real = files.find((f) => f.ext === ext);
          // A header longer than the noise (Ogg's first pages are ~4 kB) is cut to fit.
          const header = ext === 'm4a' ? MP4_FTYP : real!.bytes.subarray(0, HEADER_BYTES[ext]);
          if (withHeader) bytes.set(header.subarray(0, Math.min(header.length, bytes.length)));
          const file = path.join(dir, `noise-${n++}.${ext}`);
          writeFileSync(file, bytes);
          const outcome = await within(analyzeFile(file), 10_000, file).catch((e: unknown) => (e instanceof Error ? e : new Error(String(e))));
          if (ext === 'wav' && withHeader && !(outcome instanceof Error)) {
            expect(outcome.motion.every(Number.isFinite)).toBe(true);
            return;
          }
          expect(outcome, `${file} (${length} bytes${withHeader ? ' behind a header' : ''})`).toBeInstanceOf(AudioAnalysisError);
        },
      ),
      { numRuns: 30 },
    );
  }, 180_000);

  it('real songs with a damaged middle: refused when mostly damaged, else analysed with a warning and the tempo kept', async () => {
    let n = 0;
    await fc.assert(
      fc.asyncProperty(
        fc.nat(songs.length - 1),
        fc.double({ min: 0.05, max: 0.5, noNaN: true }),
        fc.double({ min: 0.02, max: 0.9, noNaN: true }),
        fc.nat(),
        async (which, from, share, seed) => {
          const { ext, bytes } = songs[which];
          const to = Math.min(0.98, from + share);
          const file = path.join(dir, `damaged-${n++}.${ext}`);
          writeFileSync(file, damagedMiddle(bytes, from, to, seed));
          const what = `${file}: ${ext}, ${(from * 100).toFixed(0)}–${(to * 100).toFixed(0)}% overwritten`;
          const outcome = await within(analyzeFile(file), 15_000, what).catch((e: unknown) => (e instanceof Error ? e : new Error(String(e))));
          if (outcome instanceof AudioAnalysisError) {
            expect(outcome.code, what).toBe('corrupt');
            return;
          }
          if (outcome instanceof Error) throw outcome;
          expect(to - from, `${what}: mostly damaged, yet analysed`).toBeLessThan(0.6);
          expect(outcome.motion.every(Number.isFinite), what).toBe(true);
          if (to - from >= 0.03) expect(outcome.warnings.join(' '), what).toMatch(/partly damaged|decoder had trouble|truncated/);
          // What is analysed is the song's own audio: mostly intact, it keeps its tempo.
          if (to - from < 0.2 && outcome.durationSeconds >= 6) expect(Math.abs(outcome.tempoBpm - 120), `${what}: tempo`).toBeLessThan(3);
        },
      ),
      { numRuns: 16 },
    );
  }, 240_000);

  it('a damaged Ogg whose decoder bursts far beyond full scale is silenced there and keeps its tempo', async () => {
    // Found by the property above: 2 % of the bytes overwritten at 9 %, the Vorbis decoder
    // put out |x| up to 154 for a moment, and the beat tracker found 1 beat in 8 s (60 BPM).
    const file = path.join(dir, 'burst.ogg');
    writeFileSync(file, damagedMiddle(songs[1].bytes, 0.0906230915853952, 0.1106230915853952, 0));
    const outcome = await within(analyzeFile(file), 15_000, file);
    expect(outcome.warnings.join(' ')).toMatch(/decoded to noise far louder than any audio and was silenced/);
    expect(Math.abs(outcome.tempoBpm - 120)).toBeLessThan(3);
    expect(outcome.beatTimesSeconds.length).toBeGreaterThan(12);
  }, 60_000);

  it('the burst gate silences whole blocks over 12 dB above full scale, in every channel, and nothing else', () => {
    const left = Float32Array.from({ length: 4096 }, (_, i) => 0.9 * Math.sin(i / 7));
    const right = left.slice();
    right[2500] = 154; // a burst in block 2 (2048–3071) of one channel
    left[100] = Number.NaN; // not finite: block 0
    const silenced = silenceDecoderBursts([left, right]);
    expect(silenced).toBe(2048);
    for (const c of [left, right]) {
      expect(c.subarray(0, 1024).every((v) => v === 0)).toBe(true);
      expect(c.subarray(2048, 3072).every((v) => v === 0)).toBe(true);
      expect(c[1500]).toBeCloseTo(0.9 * Math.sin(1500 / 7), 6);
      expect(c[3500]).toBeCloseTo(0.9 * Math.sin(3500 / 7), 6);
    }
    expect(burstWarnings('x.ogg', 0, 22050)).toEqual([]);
    expect(burstWarnings('x.ogg', 22050, 22050)[0]).toMatch(/1\.0 s of it decoded to noise/);
  });

  it('any float32 samples (NaN, ±Infinity, huge, denormal) at any supported rate: analysed finitely or refused', async () => {
    const special = fc.constantFrom(Number.NaN, Infinity, -Infinity, 3.4e38, -3.4e38, 1e-45, 0, 1, -1);
    await fc.assert(
      fc.asyncProperty(
        fc.constantFrom(8000, 22050, 44100, 96000),
        fc.array(fc.tuple(fc.nat(), special), { maxLength: 4 }),
        fc.float({ noNaN: true, min: -2, max: 2 }),
        async (rate, spikes, level) => {
          const samples = new Float32Array(Math.round(rate * 1.5)).fill(level);
          for (let i = 0; i < samples.length; i += 37) samples[i] = -level;
          for (const [at, value] of spikes) samples[at % samples.length] = value;
          await expectTypedOrFinite(() => analyzeSamples(samples, rate), `rate ${rate}, spikes ${JSON.stringify(spikes.map(([a, v]) => [a, String(v)]))}`);
        },
      ),
      { numRuns: 30 },
    );
  }, 120_000);
});
