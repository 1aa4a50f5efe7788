import decode from 'audio-decode';
import { describe, expect, test } from 'vitest';
import { encodeMp3, encodeOggVorbis, projectSong, renderSong } from '../../../scripts/songs/index.ts';
import { LAME_ENCODER_DELAY_SAMPLES } from '../../../scripts/songs/mp3-info-tag.ts';
import { bestLag, snrDb } from './signal.ts';

const excerpt = (sampleRateHz: number, channelCount: 1 | 2) =>
  renderSong({ ...projectSong('groove-120'), durationSeconds: 3, sampleRateHz, channelCount });

describe('MP3 and Ogg Vorbis writers', () => {
  test.each([
    ['MP3', 44100, 2],
    ['MP3', 22050, 1],
    ['MP3', 48000, 2],
    ['Ogg Vorbis', 44100, 2],
    ['Ogg Vorbis', 16000, 1],
  ] as const)('%s at %i Hz, %i channel(s): decodes to the same length, rate and channels, not delayed', async (codec, sampleRateHz, channelCount) => {
    const song = excerpt(sampleRateHz, channelCount);
    const bytes = codec === 'MP3' ? await encodeMp3(song.channels, sampleRateHz) : await encodeOggVorbis(song.channels, sampleRateHz);
    const decoded = await decode(bytes);
    expect(decoded.sampleRate).toBe(sampleRateHz);
    expect(decoded.channelData).toHaveLength(channelCount);
    for (let c = 0; c < channelCount; c++) {
      expect(decoded.channelData[c].length).toBe(song.channels[c].length);
      expect(bestLag(song.channels[c], decoded.channelData[c], 1200)).toBe(0);
      expect(snrDb(song.channels[c], decoded.channelData[c])).toBeGreaterThan(12);
    }
  });

  test('MP3 variable bitrate gets a Xing tag and decodes gapless too', async () => {
    const song = excerpt(44100, 2);
    const bytes = await encodeMp3(song.channels, 44100, { vbrQuality: 4 });
    expect(new TextDecoder().decode(bytes.subarray(36, 40))).toBe('Xing');
    const decoded = await decode(bytes);
    expect(decoded.channelData[0].length).toBe(song.channels[0].length);
    expect(bestLag(song.channels[0], decoded.channelData[0], 1200)).toBe(0);
  });

  test('without the LAME tag the decoder returns the signal delayed: the tag is what makes it exact', async () => {
    const song = excerpt(44100, 2);
    const bytes = await encodeMp3(song.channels, 44100);
    const tagFrameBytes = 144 * 192000 / 44100 | 0; // 192 kb/s: the tag frame is one audio-sized frame
    const untagged = bytes.subarray(tagFrameBytes);
    expect(untagged[0]).toBe(0xff);
    const decoded = await decode(untagged);
    expect(bestLag(song.channels[0], decoded.channelData[0], 1200)).toBe(LAME_ENCODER_DELAY_SAMPLES + 529);
  });

  test('bad input is refused with what to do', async () => {
    const mono = [new Float32Array(100)];
    await expect(encodeMp3(mono, 37800)).rejects.toThrow(/MP3 takes the sample rates .* got 37800; resample first/);
    await expect(encodeMp3([...mono, ...mono, ...mono], 44100)).rejects.toThrow(/1..2 channels, got 3/);
    await expect(encodeMp3(mono, 44100, { bitrateKbps: 100 })).rejects.toThrow(/bitrateKbps must be one of/);
    await expect(encodeOggVorbis(mono, 44100, { quality: 11 })).rejects.toThrow(/quality must be/);
  });
});
