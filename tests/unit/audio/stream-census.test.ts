// The container census (web/audio/stream-census.ts, flac-census.ts) on real encoded songs,
// on the same songs cut, damaged and fed in any chunking, and on random bytes behind real
// headers; and the verdict drawn from it (web/audio/decode-judge.ts).
import fc from 'fast-check';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { judgeDecode } from '../../../web/audio/decode-judge.ts';
import { StreamCensusBuilder, censusOf, type StreamCensus } from '../../../web/audio/stream-census.ts';
import type { AudioContainer } from '../../../web/audio/sniff.ts';
import { encodeFlac, encodeOggVorbis, projectSong, renderSong } from '../../../scripts/songs/index.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { damagedMiddle, noiseBytes } from '../../helpers/bad-inputs.ts';

const SONG_SECONDS = 6;
const songs: { container: AudioContainer; bytes: Uint8Array; seconds: number }[] = [];

beforeAll(async () => {
  // The demo song as shipped (LAME, 30.5 s), and our Vorbis and FLAC encodings of a 6 s song.
  songs.push({ container: 'mp3', bytes: new Uint8Array(readFileSync(path.join(repoRoot, 'public/songs/groove-120.mp3'))), seconds: 30.5 });
  const song = renderSong({ ...projectSong('groove-120'), durationSeconds: SONG_SECONDS, sampleRateHz: 22050, channelCount: 1 });
  songs.push({ container: 'oga', bytes: await encodeOggVorbis(song.channels, 22050), seconds: SONG_SECONDS });
  songs.push({ container: 'flac', bytes: encodeFlac(song.channels, 22050), seconds: SONG_SECONDS });
});

function share(census: StreamCensus | null): number {
  if (!census) throw new Error('no census');
  return census.validBytes / census.totalBytes;
}

describe('the stream census', () => {
  it('finds a whole song valid, and holding its own length', () => {
    for (const { container, bytes, seconds } of songs) {
      const census = censusOf(container, bytes);
      expect(share(census), container).toBeGreaterThan(0.999);
      expect(census!.impliedSeconds!, container).toBeGreaterThan(seconds - 0.1);
      expect(census!.impliedSeconds!, container).toBeLessThan(seconds + 0.2);
    }
  });

  it('gives the same census for any chunking of the bytes (Node reads 256 kB at a time)', () => {
    fc.assert(
      fc.property(fc.nat(songs.length - 1), fc.array(fc.integer({ min: 1000, max: 300_000 }), { minLength: 1, maxLength: 8 }), (which, sizes) => {
        const { container, bytes } = songs[which];
        const builder = new StreamCensusBuilder(container);
        for (let at = 0, k = 0; at < bytes.length; at += sizes[k++ % sizes.length]) builder.push(bytes.subarray(at, at + sizes[k % sizes.length]));
        expect(builder.finish()).toEqual(censusOf(container, bytes));
      }),
      { numRuns: 25 },
    );
  });

  it('a file cut short is valid as far as it goes; a damaged middle is counted out', () => {
    for (const { container, bytes, seconds } of songs) {
      const half = censusOf(container, bytes.slice(0, bytes.length >> 1))!;
      expect(share(half), container).toBeGreaterThan(0.97);
      // About half the audio (Vorbis's headers take a few kB of a small file's first half).
      expect(half.impliedSeconds!, container).toBeGreaterThan(0.3 * seconds);
      expect(half.impliedSeconds!, container).toBeLessThan(0.7 * seconds);
      const damaged = censusOf(container, damagedMiddle(bytes, 0.3, 0.6))!;
      expect(share(damaged), container).toBeGreaterThan(0.62);
      expect(share(damaged), container).toBeLessThan(0.72);
    }
  });

  it('random bytes behind a real header are next to nothing valid', () => {
    fc.assert(
      fc.property(fc.nat(songs.length - 1), fc.integer({ min: 4096, max: 200_000 }), fc.nat(), (which, length, seed) => {
        const { container, bytes } = songs[which];
        const headerBytes = container === 'mp3' ? 4 : container === 'oga' ? 3500 : 42;
        const out = noiseBytes(length, seed);
        out.set(bytes.subarray(0, headerBytes));
        expect(share(censusOf(container, out)), container).toBeLessThan(0.05);
      }),
      { numRuns: 30 },
    );
  });
});

describe('the decode verdict', () => {
  const census = (validBytes: number, impliedSeconds: number | null): StreamCensus => ({ format: 'MP3', totalBytes: 1000, validBytes, impliedSeconds, lastFrameSeconds: 0.026 });

  it('refuses a file mostly invalid, or decoding far from what its frames hold; warns when partly damaged', () => {
    expect(judgeDecode('a.mp3', census(400, 10), 10).error?.userMessage).toMatch(/"a\.mp3" looks like audio but most of it could not be decoded \(only 40% of it is valid MP3 data\)/);
    expect(judgeDecode('a.mp3', census(1000, 10), 4).error?.userMessage).toMatch(/4\.0 s of the 10\.0 s its frames hold/);
    expect(judgeDecode('a.mp3', census(1000, 10), 17).error?.userMessage).toMatch(/it decodes to 17\.0 s, but its frames hold 10\.0 s/);
    expect(judgeDecode('a.mp3', census(1000, 10), 10)).toEqual({ error: null, warnings: [] });
    const partly = judgeDecode('a.mp3', census(800, 10), 8, '3 decoder messages: MPG123_ERR ×3');
    expect(partly.error).toBeNull();
    expect(partly.warnings.join(' ')).toMatch(/"a\.mp3" is partly damaged: about 20% of it could not be decoded and was skipped \(3 decoder messages: MPG123_ERR ×3\)/);
    // No census (WAV, M4A…): only what the decoder said.
    expect(judgeDecode('a.wav', null, 3)).toEqual({ error: null, warnings: [] });
  });
});
