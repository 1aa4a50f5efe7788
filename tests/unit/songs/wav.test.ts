import decode from 'audio-decode';
import { describe, expect, test } from 'vitest';
import { decodeWav, encodeWav } from '../../../scripts/songs/wav.ts';

/** Distinct, deterministic test channels: a different sine per channel, full scale at the ends. */
function testChannels(channelCount: number, frames: number, sampleRateHz: number): Float32Array[] {
  return Array.from({ length: channelCount }, (_, c) => {
    const x = new Float32Array(frames);
    for (let n = 0; n < frames; n++) x[n] = 0.8 * Math.sin((2 * Math.PI * (220 + 110 * c) * n) / sampleRateHz);
    x[0] = 1;
    x[frames - 1] = -1;
    return x;
  });
}

describe('WAV writer', () => {
  test.each([
    [1, 8000, 'pcm16'],
    [2, 44100, 'pcm16'],
    [6, 48000, 'pcm16'],
    [3, 192000, 'float32'],
    [2, 22050, 'float32'],
  ] as const)('%i channels at %i Hz, %s: our reader and a real decoder read back the samples', async (channelCount, sampleRateHz, format) => {
    const frames = 1234;
    const channels = testChannels(channelCount, frames, sampleRateHz);
    const bytes = encodeWav(channels, sampleRateHz, { format });
    const bytesPerSample = format === 'pcm16' ? 2 : 4;
    const headerBytes = channelCount > 2 || format === 'float32' ? 68 : 44;
    expect(bytes.length).toBe(headerBytes + frames * channelCount * bytesPerSample);
    // Rounding (half a step) plus the 32767-up / 32768-down scale difference (a step at full scale).
    const tolerance = format === 'pcm16' ? 1.5 / 32767 : 0;
    const ours = decodeWav(bytes);
    expect(ours.sampleRateHz).toBe(sampleRateHz);
    expect(ours.isFloat).toBe(format === 'float32');
    const theirs = await decode(bytes);
    expect(theirs.sampleRate).toBe(sampleRateHz);
    for (const decoded of [ours.channels, theirs.channelData]) {
      expect(decoded).toHaveLength(channelCount);
      for (let c = 0; c < channelCount; c++) {
        expect(decoded[c].length).toBe(frames);
        let maxError = 0;
        for (let n = 0; n < frames; n++) maxError = Math.max(maxError, Math.abs(decoded[c][n] - channels[c][n]));
        expect(maxError).toBeLessThanOrEqual(tolerance + 1e-7);
      }
    }
  });

  test('PCM16 clips out-of-range samples instead of wrapping', () => {
    const bytes = encodeWav([Float32Array.from([1.5, -2, 0.5])], 16000);
    const { channels } = decodeWav(bytes);
    expect(Array.from(channels[0])).toEqual([32767 / 32768, -32767 / 32768, Math.round(0.5 * 32767) / 32768]);
  });

  test('bad input is refused with what to do', () => {
    const one = new Float32Array(10);
    expect(() => encodeWav([], 44100)).toThrow(/1..6 channels, got 0/);
    expect(() => encodeWav(Array.from({ length: 7 }, () => one), 44100)).toThrow(/1..6 channels, got 7/);
    expect(() => encodeWav([one, new Float32Array(9)], 44100)).toThrow(/same length; got 10, 9/);
    expect(() => encodeWav([one], 4000)).toThrow(/8000..192000, got 4000/);
    expect(() => decodeWav(new Uint8Array(20))).toThrow(/not a WAV file/);
  });
});
