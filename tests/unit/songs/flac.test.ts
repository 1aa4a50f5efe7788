import decode from 'audio-decode';
import { createHash } from 'node:crypto';
import { describe, expect, test } from 'vitest';
import { encodeFlac } from '../../../scripts/songs/flac.ts';
import { projectSong, renderSong } from '../../../scripts/songs/index.ts';

function channelsOf(channelCount: number, frames: number): Float32Array[] {
  const song = renderSong({ ...projectSong('waltz-90'), durationSeconds: frames / 44100 + 0.01, channelCount: 2 });
  // Extra channels are scaled, inverted copies so each channel differs.
  return Array.from({ length: channelCount }, (_, c) => {
    const source = song.channels[c % 2].subarray(0, frames);
    return c < 2 ? Float32Array.from(source) : Float32Array.from(source, (x) => -x * (0.9 - 0.1 * c));
  });
}

describe('FLAC writer (verbatim subframes)', () => {
  test.each([
    [1, 8000, 16, 4096],
    [2, 44100, 16, 4096],
    [2, 44100, 24, 1152],
    [6, 48000, 24, 4096],
    [8, 96000, 16, 4096],
    [2, 37800, 16, 100],
    [2, 192000, 24, 65535],
  ] as const)('%i ch, %i Hz, %i bit, blocks of %i: a real FLAC decoder gives back exactly the samples', async (channelCount, sampleRateHz, bits, blockSize) => {
    const frames = 30001; // not a multiple of any block size: the last frame is short
    const channels = channelsOf(channelCount, frames);
    const bytes = encodeFlac(channels, sampleRateHz, { bitsPerSample: bits, blockSize });
    const decoded = await decode(bytes);
    expect(decoded.sampleRate).toBe(sampleRateHz);
    expect(decoded.channelData).toHaveLength(channelCount);
    // Decoders differ on the scale (this one divides by 2^(bits−1) − 1, others by 2^(bits−1)):
    // take whichever fits, then every sample must be the integer we wrote. Float32 output
    // holds 24-bit integers to within half a step.
    const full = 2 ** (bits - 1);
    const tolerance = bits === 16 ? 0.01 : 0.51;
    const written = channels.map((ch) => Int32Array.from(ch, (x) => Math.round(Math.max(-1, Math.min(1, x)) * (full - 1))));
    const errorAt = (scale: number): number => {
      let worst = 0;
      for (let c = 0; c < channelCount; c++) {
        for (let n = 0; n < frames; n++) worst = Math.max(worst, Math.abs(decoded.channelData[c][n] * scale - written[c][n]));
      }
      return worst;
    };
    for (let c = 0; c < channelCount; c++) expect(decoded.channelData[c].length).toBe(frames);
    expect(Math.min(errorAt(full), errorAt(full - 1))).toBeLessThanOrEqual(tolerance);
  });

  test('STREAMINFO holds the rate, channels, bits, length and the MD5 of the audio', () => {
    const channels = channelsOf(2, 5000);
    const bytes = encodeFlac(channels, 44100, { bitsPerSample: 16 });
    expect(new TextDecoder().decode(bytes.subarray(0, 4))).toBe('fLaC');
    const info = new DataView(bytes.buffer, bytes.byteOffset + 8, 34);
    expect(info.getUint16(0)).toBe(4096);
    const packed = (BigInt(info.getUint32(10)) << 32n) | BigInt(info.getUint32(14));
    expect(Number(packed >> 44n)).toBe(44100);
    expect(Number((packed >> 41n) & 7n) + 1).toBe(2);
    expect(Number((packed >> 36n) & 31n) + 1).toBe(16);
    expect(Number(packed & 0xfffffffffn)).toBe(5000);
    const pcm = Buffer.alloc(5000 * 2 * 2);
    for (let n = 0; n < 5000; n++) {
      for (let c = 0; c < 2; c++) pcm.writeInt16LE(Math.round(channels[c][n] * 32767), (n * 2 + c) * 2);
    }
    expect(Buffer.from(bytes.subarray(26, 42)).toString('hex')).toBe(createHash('md5').update(pcm).digest('hex'));
  });

  test('a corrupted frame fails its CRC-16 (or its header its CRC-8): the decoder drops it', async () => {
    const channels = channelsOf(1, 8192);
    const bytes = encodeFlac(channels, 44100, { blockSize: 4096 });
    const good = await decode(bytes);
    expect(good.channelData[0].length).toBe(8192);
    const corrupted = bytes.slice();
    corrupted[corrupted.length - 100] ^= 0x40; // a sample in the last frame; its CRC-16 no longer matches
    const decodedLength = (b: Uint8Array): Promise<number> =>
      decode(b).then(
        (d) => d.channelData[0].length,
        () => -1,
      );
    expect(await decodedLength(corrupted)).not.toBe(8192);
    const badHeader = bytes.slice();
    badHeader[42 + 5] ^= 0x01; // the first frame's block-size field
    expect(await decodedLength(badHeader)).not.toBe(8192);
  });

  test('bad input is refused with what to do', () => {
    const one = new Float32Array(10);
    expect(() => encodeFlac(Array.from({ length: 9 }, () => one), 44100)).toThrow(/1..8 channels, got 9/);
    expect(() => encodeFlac([one], 44100, { blockSize: 8 })).toThrow(/blockSize must be an integer 16..65535/);
  });
});
