// Which MP3s are decoded in parts, and how they are cut (mp3-parts.ts); the burst gate that
// judges the parts' samples as the whole decode's (decode-judge.ts BurstGate). That the
// parts' samples equal the whole decode's is checked in Chromium: tests/browser/audio-parts.test.ts.
import fc from 'fast-check';
import { beforeAll, describe, expect, test } from 'vitest';
import { longSong, renderSong } from '../../../scripts/songs/index.ts';
import { encodeMp3 } from '../../../scripts/songs/lossy.ts';
import { BurstGate, silenceDecoderBursts } from '../../../web/audio/decode-judge.ts';
import { planMp3Parts } from '../../../web/audio/mp3-parts.ts';
import { mp3Header } from '../../../web/audio/stream-census.ts';

const SECONDS = 60;
let tagged: Uint8Array;
/** Bytes of the tag frame (48 kHz, 192 kb/s, unpadded). */
const TAG_FRAME = (144 * 192_000) / 48_000;

beforeAll(async () => {
  const song = renderSong(longSong(SECONDS, { sampleRateHz: 48_000 }));
  tagged = await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 192 });
}, 60_000);

function frameOffsets(b: Uint8Array): number[] {
  const out: number[] = [];
  for (let i = 0, h = mp3Header(b, 0); h; i += h.lengthBytes, h = mp3Header(b, i)) out.push(i);
  return out;
}

function concat(...pieces: Uint8Array[]): Uint8Array {
  const out = new Uint8Array(pieces.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of pieces) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

describe('planMp3Parts', () => {
  test('a gapless MP3 is cut into parts that cover it, each later one with a warm-up', () => {
    const plan = planMp3Parts(tagged);
    expect(plan).not.toBeNull();
    const { parts, totalSamples, sampleRateHz, channelCount } = plan!;
    expect(sampleRateHz).toBe(48_000);
    expect(channelCount).toBe(2);
    // The tag's length: exactly the encoder's input.
    expect(totalSamples).toBe(SECONDS * 48_000);
    expect(parts[0].start).toBe(0);
    expect(parts[0].warmUpSamples).toBe(0);
    expect(parts.at(-1)!.end).toBe(tagged.length);
    // First part about 4 s of audio, later ones about 8 s.
    expect((parts[0].end - TAG_FRAME) / (192_000 / 8)).toBeCloseTo(4, 0);
    expect(parts.length).toBe(1 + Math.ceil((SECONDS - 4) / 8));
    for (let k = 1; k < parts.length; k++) {
      const p = parts[k];
      expect(p.warmUpSamples % 1152).toBe(0);
      const warmUpFrames = p.warmUpSamples / 1152;
      expect(warmUpFrames).toBeGreaterThanOrEqual(4);
      expect(p.checkSamples).toBe(2 * 1152);
      // The warm-up frames are the previous part's last frames, in bytes.
      const frameBytes = (parts[k - 1].end - p.start) / warmUpFrames;
      expect(frameBytes).toBeGreaterThan(570);
      expect(frameBytes).toBeLessThan(580);
      expect(p.start).toBeLessThan(parts[k - 1].end);
    }
  });

  test('an ID3v2 tag before and an ID3v1 tag after still qualify', () => {
    const id3v2 = new Uint8Array(10 + 300);
    id3v2.set([0x49, 0x44, 0x33, 3, 0, 0, 0, 0, 2, 300 - 256]);
    const id3v1 = new Uint8Array(128);
    id3v1.set([0x54, 0x41, 0x47]);
    const plan = planMp3Parts(concat(id3v2, tagged, id3v1));
    expect(plan?.parts[0].start).toBe(0);
    expect(plan?.parts.at(-1)!.end).toBe(id3v2.length + tagged.length + id3v1.length);
    expect(plan?.totalSamples).toBe(SECONDS * 48_000);
  });

  test('files decoded whole instead: no tag, damage, junk, a cut frame, a tag that disagrees, too short', () => {
    expect(planMp3Parts(tagged.subarray(TAG_FRAME)), 'no Xing/Info tag').toBeNull();
    const broken = tagged.slice();
    broken[frameOffsets(tagged)[1000]] = 0;
    expect(planMp3Parts(broken), 'a frame header broken mid-file').toBeNull();
    expect(planMp3Parts(concat(tagged, new Uint8Array(500).fill(0x55))), 'junk after').toBeNull();
    expect(planMp3Parts(tagged.subarray(0, tagged.length - 100)), 'cut inside the last frame').toBeNull();
    const miscounted = tagged.slice();
    // The Xing frame count (after the 4-byte header, 32 bytes of side info, "Info" and the flags).
    const countAt = 4 + 32 + 8;
    miscounted[countAt + 3] ^= 1;
    expect(planMp3Parts(miscounted), 'the tag counts other frames').toBeNull();
    expect(planMp3Parts(tagged, { minSeconds: SECONDS + 1 }), 'shorter than minSeconds').toBeNull();
  });

  test('parts of any size cover the file: no gap, each later one overlapping by its warm-up', () => {
    fc.assert(
      fc.property(fc.double({ min: 0.5, max: 20, noNaN: true }), fc.double({ min: 1, max: 40, noNaN: true }), (first, each) => {
        const plan = planMp3Parts(tagged, { firstPartSeconds: first, partSeconds: each });
        expect(plan).not.toBeNull();
        const parts = plan!.parts;
        expect(parts[0].start).toBe(0);
        expect(parts.at(-1)!.end).toBe(tagged.length);
        for (let k = 1; k < parts.length; k++) {
          expect(parts[k].start).toBeLessThan(parts[k - 1].end);
          expect(parts[k].end).toBeGreaterThan(parts[k - 1].end);
          // Frame bytes are 576 or 577 here: the overlap is the warm-up.
          const overlap = parts[k - 1].end - parts[k].start;
          expect(Math.round(overlap / 576.5)).toBe(parts[k].warmUpSamples / 1152);
        }
      }),
      { numRuns: 40 },
    );
  });
});

describe('BurstGate', () => {
  test('pieces of any size are silenced where the whole signal would be, and come out in order', () => {
    fc.assert(
      fc.property(
        fc.array(fc.integer({ min: 0, max: 5000 }), { minLength: 1, maxLength: 8 }),
        fc.array(fc.integer({ min: 0, max: 19_999 }), { maxLength: 6 }),
        (sizes, bursts) => {
          const length = 20_000;
          const left = Float32Array.from({ length }, (_, i) => Math.sin(i * 0.01) * 0.5);
          const right = Float32Array.from({ length }, (_, i) => Math.cos(i * 0.013) * 0.5);
          for (const at of bursts) (at % 2 ? left : right)[at] = at % 3 ? 40 : Number.NaN;
          const expected = [left.slice(), right.slice()];
          const expectedSilenced = silenceDecoderBursts(expected);
          const gate = new BurstGate();
          const out = [new Float32Array(length), new Float32Array(length)];
          let written = 0;
          let start = 0;
          const take = (pieces: Float32Array[]): void => {
            pieces.forEach((p, c) => out[c].set(p, written));
            written += pieces[0]?.length ?? 0;
          };
          for (const size of [...sizes, length]) {
            const end = Math.min(length, start + size);
            take(gate.push([left.subarray(start, end), right.subarray(start, end)]));
            expect(written + gate.pending).toBe(end);
            start = end;
            if (start === length) break;
          }
          take(gate.flush());
          expect(written).toBe(length);
          expect(gate.silenced).toBe(expectedSilenced);
          expect(Array.from(out[0])).toEqual(Array.from(expected[0]));
          expect(Array.from(out[1])).toEqual(Array.from(expected[1]));
        },
      ),
      { numRuns: 60 },
    );
  });
});
