// MP3 and Ogg Vorbis writers for test fixtures and the songs script, on wasm-media-encoders
// (the reference LAME and libvorbis compiled to WebAssembly; MIT; one package for both).
//
//   await encodeMp3(channels, sampleRateHz, { bitrateKbps?: 192 } | { vbrQuality?: 0..9 }) -> Uint8Array
//   await encodeOggVorbis(channels, sampleRateHz, { quality?: -1..10 (default 5) }) -> Uint8Array
//
// Both take 1 or 2 channels (the encoders' limit). MP3 takes the MPEG rates only (8, 11.025,
// 12, 16, 22.05, 24, 32, 44.1, 48 kHz); Vorbis any rate 8..192 kHz. The MP3 carries a
// LAME gapless tag (mp3-info-tag.ts), so decoders that read it (FFmpeg/Chromium, mpg123)
// return exactly the input's length with no delay; Ogg Vorbis is sample-exact by design.

import { createMp3Encoder, createOggEncoder, type WasmMediaEncoder } from 'wasm-media-encoders';
import { withLameInfoTag } from './mp3-info-tag.ts';
import { checkChannels } from './wav.ts';

export const MP3_SAMPLE_RATES_HZ = [8000, 11025, 12000, 16000, 22050, 24000, 32000, 44100, 48000] as const;
type Mp3SampleRate = (typeof MP3_SAMPLE_RATES_HZ)[number];
const MP3_BITRATES_KBPS = [8, 16, 24, 32, 40, 48, 64, 80, 96, 112, 128, 160, 192, 224, 256, 320] as const;
type Mp3Bitrate = (typeof MP3_BITRATES_KBPS)[number];

export type Mp3Options = { bitrateKbps?: number; vbrQuality?: undefined } | { vbrQuality: number; bitrateKbps?: undefined };

export interface OggVorbisOptions {
  /** libvorbis quality, −1 (smallest) .. 10 (best); default 5 (≈ 160 kb/s stereo). */
  quality?: number;
}

// Feeding the encoder in blocks keeps its WebAssembly heap small for hour-long inputs.
const BLOCK_FRAMES = 1 << 16;

function checkStereoAtMost(channels: readonly Float32Array[], sampleRateHz: number, codec: string): 1 | 2 {
  checkChannels(channels, sampleRateHz, 2);
  if (channels.length !== 1 && channels.length !== 2) {
    throw new Error(`${codec} takes 1 or 2 channels, got ${channels.length}; use WAV or FLAC for more`);
  }
  return channels.length;
}

function isMp3SampleRate(rate: number): rate is Mp3SampleRate {
  return (MP3_SAMPLE_RATES_HZ as readonly number[]).includes(rate);
}

function isMp3Bitrate(kbps: number): kbps is Mp3Bitrate {
  return (MP3_BITRATES_KBPS as readonly number[]).includes(kbps);
}

/** Runs the whole input through a configured encoder; copies its output (the encoder owns it). */
function drain<T extends 'audio/mpeg' | 'audio/ogg'>(encoder: WasmMediaEncoder<T>, channels: readonly Float32Array[]): Uint8Array {
  const pieces: Uint8Array[] = [];
  const frames = channels[0].length;
  for (let start = 0; start < frames; start += BLOCK_FRAMES) {
    const end = Math.min(frames, start + BLOCK_FRAMES);
    pieces.push(encoder.encode(channels.map((c) => c.subarray(start, end))).slice());
  }
  pieces.push(encoder.finalize().slice());
  const total = pieces.reduce((n, p) => n + p.length, 0);
  const bytes = new Uint8Array(total);
  let offset = 0;
  for (const piece of pieces) {
    bytes.set(piece, offset);
    offset += piece.length;
  }
  return bytes;
}

export async function encodeMp3(
  channels: readonly Float32Array[],
  sampleRateHz: number,
  options: Mp3Options = {},
): Promise<Uint8Array> {
  const channelCount = checkStereoAtMost(channels, sampleRateHz, 'MP3');
  if (!isMp3SampleRate(sampleRateHz)) {
    throw new Error(`MP3 takes the sample rates ${MP3_SAMPLE_RATES_HZ.join(', ')} Hz, got ${sampleRateHz}; resample first`);
  }
  const encoder = await createMp3Encoder();
  if (options.vbrQuality !== undefined) {
    if (!(options.vbrQuality >= 0 && options.vbrQuality <= 9)) {
      throw new Error(`MP3 vbrQuality must be 0 (best) .. 9, got ${options.vbrQuality}`);
    }
    encoder.configure({ channels: channelCount, sampleRate: sampleRateHz, vbrQuality: options.vbrQuality });
    return withLameInfoTag(drain(encoder, channels), { sampleCount: channels[0].length, isVbr: true });
  }
  const bitrate = options.bitrateKbps ?? 192;
  if (!isMp3Bitrate(bitrate)) throw new Error(`MP3 bitrateKbps must be one of ${MP3_BITRATES_KBPS.join(', ')}, got ${bitrate}`);
  encoder.configure({ channels: channelCount, sampleRate: sampleRateHz, bitrate });
  return withLameInfoTag(drain(encoder, channels), { sampleCount: channels[0].length, isVbr: false });
}

export async function encodeOggVorbis(
  channels: readonly Float32Array[],
  sampleRateHz: number,
  options: OggVorbisOptions = {},
): Promise<Uint8Array> {
  const channelCount = checkStereoAtMost(channels, sampleRateHz, 'Ogg Vorbis');
  const quality = options.quality ?? 5;
  if (!(quality >= -1 && quality <= 10)) throw new Error(`Ogg Vorbis quality must be −1 .. 10, got ${quality}`);
  const encoder = await createOggEncoder();
  encoder.configure({ channels: channelCount, sampleRate: sampleRateHz, vbrQuality: quality });
  return drain(encoder, channels);
}
