// FLAC writer for test fixtures: a small, correct encoder with VERBATIM subframes (no
// prediction, so files are as large as WAV; fine for fixtures). npm has no maintained
// pure-JS/WASM FLAC encoder, and a verbatim stream exercises every part a decoder must
// parse: STREAMINFO (with the MD5 of the audio), frame headers with CRC-8, UTF-8 frame
// numbers and 16-bit block sizes, and frame CRC-16.
//
//   encodeFlac(channels, sampleRateHz, { bitsPerSample?: 16 | 24, blockSize?: 4096 }) -> Uint8Array
//
// 1..8 channels (independent), 8 kHz..192 kHz. A float sample x becomes
// round(x · (2^(bits−1) − 1)) after clipping to [−1, 1]; decoders divide by 2^(bits−1).

import { createHash } from 'node:crypto';
import { checkChannels } from './wav.ts';

export interface FlacOptions {
  bitsPerSample?: 16 | 24;
  /** Samples per channel per frame, 16..65535; the last frame may be shorter. */
  blockSize?: number;
}

const SAMPLE_SIZE_CODES: Record<16 | 24, number> = { 16: 0b100, 24: 0b110 };
const SAMPLE_RATE_CODES = new Map<number, number>([
  [88200, 0b0001], [176400, 0b0010], [192000, 0b0011], [8000, 0b0100], [16000, 0b0101], [22050, 0b0110],
  [24000, 0b0111], [32000, 0b1000], [44100, 0b1001], [48000, 0b1010], [96000, 0b1011],
]);

/** The frame header's sample-rate code and the bytes that follow it (streaming decoders want it in every frame). */
function sampleRateField(sampleRateHz: number): { code: number; extra: number[] } {
  const code = SAMPLE_RATE_CODES.get(sampleRateHz);
  if (code !== undefined) return { code, extra: [] };
  if (sampleRateHz % 1000 === 0 && sampleRateHz / 1000 <= 255) return { code: 0b1100, extra: [sampleRateHz / 1000] };
  if (sampleRateHz <= 65535) return { code: 0b1101, extra: [sampleRateHz >> 8, sampleRateHz & 0xff] };
  if (sampleRateHz % 10 === 0) return { code: 0b1110, extra: [sampleRateHz / 10 >> 8, (sampleRateHz / 10) & 0xff] };
  return { code: 0b0000, extra: [] }; // from STREAMINFO
}

let crc8Table: Uint8Array | null = null;
let crc16Table: Uint16Array | null = null;

/** CRC-8, polynomial x^8 + x^2 + x + 1 (0x07), init 0: FLAC frame header check. */
export function crc8(bytes: Uint8Array): number {
  if (!crc8Table) {
    crc8Table = new Uint8Array(256);
    for (let i = 0; i < 256; i++) {
      let c = i;
      for (let k = 0; k < 8; k++) c = c & 0x80 ? ((c << 1) ^ 0x07) & 0xff : (c << 1) & 0xff;
      crc8Table[i] = c;
    }
  }
  let crc = 0;
  for (let i = 0; i < bytes.length; i++) crc = crc8Table[crc ^ bytes[i]];
  return crc;
}

/** CRC-16, polynomial 0x8005 not reflected, init 0: FLAC whole-frame check. */
export function crc16Flac(bytes: Uint8Array): number {
  if (!crc16Table) {
    crc16Table = new Uint16Array(256);
    for (let i = 0; i < 256; i++) {
      let c = i << 8;
      for (let k = 0; k < 8; k++) c = c & 0x8000 ? ((c << 1) ^ 0x8005) & 0xffff : (c << 1) & 0xffff;
      crc16Table[i] = c;
    }
  }
  let crc = 0;
  for (let i = 0; i < bytes.length; i++) crc = ((crc << 8) & 0xffff) ^ crc16Table[(crc >> 8) ^ bytes[i]];
  return crc;
}

/** FLAC's "UTF-8" coding of a frame number (up to 36 bits). */
function utf8Number(value: number): number[] {
  if (value < 0x80) return [value];
  const bytes: number[] = [];
  let remaining = value;
  let lengthBytes = 2;
  while (remaining >= 2 ** (5 * lengthBytes + 1)) lengthBytes++;
  for (let i = 0; i < lengthBytes - 1; i++) {
    bytes.unshift(0x80 | (remaining & 0x3f));
    remaining = Math.floor(remaining / 64);
  }
  const lead = (0xff << (8 - lengthBytes)) & 0xff;
  bytes.unshift(lead | remaining);
  return bytes;
}

function toIntegers(channels: readonly Float32Array[], bitsPerSample: number): Int32Array[] {
  const scale = 2 ** (bitsPerSample - 1) - 1;
  return channels.map((channel) => {
    const ints = new Int32Array(channel.length);
    for (let n = 0; n < channel.length; n++) {
      const x = channel[n];
      ints[n] = Math.round((x > 1 ? 1 : x < -1 ? -1 : x) * scale);
    }
    return ints;
  });
}

/** MD5 of the samples interleaved, little-endian, as STREAMINFO wants. */
function audioMd5(ints: readonly Int32Array[], bytesPerSample: number): Uint8Array {
  const hash = createHash('md5');
  const frames = ints[0].length;
  const chunkFrames = 8192;
  const chunk = new Uint8Array(chunkFrames * ints.length * bytesPerSample);
  for (let start = 0; start < frames; start += chunkFrames) {
    const end = Math.min(frames, start + chunkFrames);
    let p = 0;
    for (let n = start; n < end; n++) {
      for (const channel of ints) {
        const v = channel[n];
        for (let b = 0; b < bytesPerSample; b++) chunk[p++] = (v >> (8 * b)) & 0xff;
      }
    }
    hash.update(chunk.subarray(0, p));
  }
  return new Uint8Array(hash.digest());
}

export function encodeFlac(channels: readonly Float32Array[], sampleRateHz: number, options: FlacOptions = {}): Uint8Array {
  const frames = checkChannels(channels, sampleRateHz, 8);
  const bitsPerSample = options.bitsPerSample ?? 16;
  if (bitsPerSample !== 16 && bitsPerSample !== 24) throw new Error(`FLAC bitsPerSample must be 16 or 24, got ${String(bitsPerSample)}`);
  const requestedBlockSize = options.blockSize ?? 4096;
  if (!Number.isInteger(requestedBlockSize) || requestedBlockSize < 16 || requestedBlockSize > 65535) {
    throw new Error(`FLAC blockSize must be an integer 16..65535, got ${requestedBlockSize}`);
  }
  // A stream shorter than one block gets a block that fits it (STREAMINFO sizes stay ≥ 16).
  const blockSize = Math.max(16, Math.min(requestedBlockSize, frames));
  const rateField = sampleRateField(sampleRateHz);
  const channelCount = channels.length;
  const bytesPerSample = bitsPerSample / 8;
  const ints = toIntegers(channels, bitsPerSample);
  const frameCount = Math.max(1, Math.ceil(frames / blockSize));
  const headerRoom = 16; // sync..CRC-8: 4 + 7 (frame number) + 2 (block size) + 2 (rate) + 1
  const maxFrameBytes = headerRoom + channelCount * (1 + blockSize * bytesPerSample) + 2;
  const out = new Uint8Array(4 + 4 + 34 + frameCount * maxFrameBytes);
  out.set([0x66, 0x4c, 0x61, 0x43], 0); // "fLaC"
  out[4] = 0x80; // last metadata block, type 0 = STREAMINFO
  out[7] = 34;
  const info = new DataView(out.buffer, 8, 34);
  let p = 42;
  let minFrameBytes = Number.POSITIVE_INFINITY;
  let largestFrameBytes = 0;
  for (let f = 0; f < frameCount; f++) {
    const start = f * blockSize;
    const size = Math.max(0, Math.min(blockSize, frames - start));
    if (size === 0) break; // an empty input has no frames
    const frameStart = p;
    out[p++] = 0xff;
    out[p++] = 0xf8; // sync, reserved 0, fixed block size
    out[p++] = 0x70 | rateField.code; // block size: 16-bit (size − 1) follows
    out[p++] = ((channelCount - 1) << 4) | (SAMPLE_SIZE_CODES[bitsPerSample] << 1);
    for (const b of utf8Number(f)) out[p++] = b;
    out[p++] = (size - 1) >> 8;
    out[p++] = (size - 1) & 0xff;
    for (const b of rateField.extra) out[p++] = b;
    out[p] = crc8(out.subarray(frameStart, p));
    p++;
    for (const channel of ints) {
      out[p++] = 0b00000010; // zero pad, VERBATIM (000001), no wasted bits
      for (let n = start; n < start + size; n++) {
        const v = channel[n];
        for (let b = bytesPerSample - 1; b >= 0; b--) out[p++] = (v >> (8 * b)) & 0xff;
      }
    }
    const crc = crc16Flac(out.subarray(frameStart, p));
    out[p++] = crc >> 8;
    out[p++] = crc & 0xff;
    minFrameBytes = Math.min(minFrameBytes, p - frameStart);
    largestFrameBytes = Math.max(largestFrameBytes, p - frameStart);
  }
  info.setUint16(0, blockSize);
  info.setUint16(2, blockSize);
  const setUint24 = (offset: number, value: number): void => {
    info.setUint8(offset, (value >> 16) & 0xff);
    info.setUint16(offset + 1, value & 0xffff);
  };
  setUint24(4, Number.isFinite(minFrameBytes) ? minFrameBytes : 0);
  setUint24(7, largestFrameBytes);
  // 20 bits rate, 3 bits channels − 1, 5 bits bits − 1, 36 bits total samples.
  info.setUint8(10, (sampleRateHz >> 12) & 0xff);
  info.setUint8(11, (sampleRateHz >> 4) & 0xff);
  info.setUint8(12, ((sampleRateHz & 0xf) << 4) | ((channelCount - 1) << 1) | ((bitsPerSample - 1) >> 4));
  info.setUint8(13, (((bitsPerSample - 1) & 0xf) << 4) | (Math.floor(frames / 2 ** 32) & 0xf));
  info.setUint32(14, frames >>> 0);
  out.set(audioMd5(ints, bytesPerSample), 8 + 18);
  return out.slice(0, p);
}
