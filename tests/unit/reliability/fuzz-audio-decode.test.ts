// Fuzzing the whole Node audio path with real decoders: small WAV, FLAC, MP3 and Ogg
// files with bytes overwritten and ends cut, and sample arrays of any float32 values.
// decode + analyse either succeeds with finite features or throws AudioAnalysisError;
// each run ends within a time bound.
import fc from 'fast-check';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { analyzeFile } from '../../../web/audio/analyze-file.ts';
import { analyzeSamples } from '../../../web/audio/analyze.ts';
import { AudioAnalysisError } from '../../../web/audio/errors.ts';
import { encodeFlac, encodeMp3, encodeOggVorbis, encodeWav, projectSong, renderSong } from '../../../scripts/songs/index.ts';
import { within } from '../../helpers/bad-inputs.ts';

let dir = '';
const files: { ext: string; bytes: Uint8Array }[] = [];

beforeAll(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'fuzz-decode-'));
  const song = renderSong({ ...projectSong('groove-120'), durationSeconds: 2, sampleRateHz: 22050, channelCount: 1 });
  files.push({ ext: 'wav', bytes: encodeWav(song.channels, 22050) });
  files.push({ ext: 'flac', bytes: encodeFlac(song.channels, 22050) });
  files.push({ ext: 'mp3', bytes: await encodeMp3(song.channels, 22050, { bitrateKbps: 64 }) });
  files.push({ ext: 'ogg', bytes: await encodeOggVorbis(song.channels, 22050) });
});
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
