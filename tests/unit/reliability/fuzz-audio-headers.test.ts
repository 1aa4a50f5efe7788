// Property-based fuzzing of the bytes web/audio parses itself before any decoder runs:
// container sniffing, the WAV chunk walk, FLAC STREAMINFO, the MP3 frame header and the
// Vorbis identification header (sample rate, declared length, duration estimate). On
// any bytes they return a value or null: never throw, never loop without bound.
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { declaredSampleCount, estimateDurationSeconds, sniffContainer, sniffSampleRateHz } from '../../../web/audio/sniff.ts';
import { encodeFlac, encodeWav } from '../../../scripts/songs/index.ts';

/** Valid file heads to mutate: the fuzzer then spends its time near the real formats. */
function seedHeads(): Uint8Array[] {
  const x = new Float32Array(4410);
  for (let i = 0; i < x.length; i++) x[i] = Math.sin(i / 10) * 0.5;
  const wav = encodeWav([x, x], 44100).slice(0, 512);
  const wavFloat6 = encodeWav([x, x, x, x, x, x], 192000, { format: 'float32' }).slice(0, 512);
  const flac = encodeFlac([x], 8000).slice(0, 512);
  const id3mp3 = new Uint8Array([0x49, 0x44, 0x33, 3, 0, 0, 0, 0, 0, 10, ...new Uint8Array(10), 0xff, 0xfb, 0x90, 0x64, ...new Uint8Array(400)]);
  const mp3 = new Uint8Array([0xff, 0xfb, 0x90, 0x64, ...new Uint8Array(400)]);
  const vorbisId = new Uint8Array(128);
  vorbisId.set([0x4f, 0x67, 0x67, 0x53], 0); // OggS
  vorbisId.set([1, ...new TextEncoder().encode('vorbis')], 28);
  new DataView(vorbisId.buffer).setUint32(40, 44100, true);
  new DataView(vorbisId.buffer).setInt32(48, 128000, true);
  return [wav, wavFloat6, flac, id3mp3, mp3, vorbisId];
}

/** A valid head with some bytes overwritten and the end cut anywhere. */
const mutatedHead = fc
  .tuple(
    fc.constantFrom(...seedHeads()),
    fc.array(fc.tuple(fc.nat(511), fc.integer({ min: 0, max: 255 })), { maxLength: 12 }),
    fc.nat(512),
  )
  .map(([head, edits, cut]) => {
    const out = head.slice(0, Math.max(0, Math.min(head.length, cut)));
    for (const [at, value] of edits) if (at < out.length) out[at] = value;
    return out;
  });

const anyBytes = fc.oneof(fc.uint8Array({ maxLength: 600 }), mutatedHead);

function checkAll(bytes: Uint8Array, fileBytes: number): void {
  const container = sniffContainer(bytes);
  expect(container === null || typeof container === 'string').toBe(true);
  const rate = sniffSampleRateHz(bytes);
  expect(rate === null || (Number.isInteger(rate) && rate >= 0)).toBe(true);
  const declared = declaredSampleCount(bytes);
  expect(declared === null || (Number.isFinite(declared) && declared >= 0)).toBe(true);
  const estimate = estimateDurationSeconds(bytes, fileBytes);
  // An estimate may be huge (a header can claim anything) but is a number, not NaN.
  expect(estimate === null || !Number.isNaN(estimate)).toBe(true);
}

describe('audio header parsing (fuzzed)', () => {
  it('never throws on random or mutated heads, also inside a larger buffer (byteOffset ≠ 0)', () => {
    fc.assert(
      fc.property(anyBytes, fc.nat(64), fc.integer({ min: 0, max: 2 ** 31 }), (bytes, pad, fileBytes) => {
        checkAll(bytes, Math.max(fileBytes, bytes.length));
        const wrapped = new Uint8Array(bytes.length + pad);
        wrapped.set(bytes, pad);
        checkAll(wrapped.subarray(pad), bytes.length);
      }),
      { numRuns: 3000 },
    );
  });

  it('walks a WAV whose chunk sizes are all 0 or all 0xFFFFFFFF in bounded time', () => {
    for (const size of [0, 0xffffffff, 0x7fffffff]) {
      const bytes = new Uint8Array(4096);
      bytes.set(new TextEncoder().encode('RIFF'), 0);
      bytes.set(new TextEncoder().encode('WAVE'), 8);
      for (let offset = 12; offset + 8 <= bytes.length; offset += 8) {
        bytes.set(new TextEncoder().encode('junk'), offset);
        new DataView(bytes.buffer).setUint32(offset + 4, size, true);
      }
      const started = performance.now();
      checkAll(bytes, bytes.length);
      expect(performance.now() - started).toBeLessThan(500);
    }
  });
});
