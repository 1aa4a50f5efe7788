// The FLAC part of the stream census (stream-census.ts): the metadata blocks are passed
// over, then each frame header is checked as the format defines it (sync code, reserved
// bits, the coded frame/sample number, CRC-8) and must agree with STREAMINFO and with
// the frames before it, so a sync pattern inside compressed data is not taken for one.
// A frame's bytes count as valid up to the next accepted header, if no longer than the
// largest frame STREAMINFO allows; the accepted frames' block sizes give the length.
import type { Scanner, StreamCensus } from './stream-census.ts';

/** Longest frame header (sync 2, codes 2, number 7, block size 2, rate 2, CRC 1). */
const HEADER_MAX = 16;

const CRC8 = (() => {
  const table = new Uint8Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 0x80 ? ((c << 1) ^ 0x07) & 0xff : (c << 1) & 0xff;
    table[n] = c;
  }
  return table;
})();

interface FrameHeader {
  /** Frame number (fixed block size) or first sample number (variable). */
  readonly number: number;
  readonly blockSize: number;
  /** What every frame of one stream shares: blocking strategy, rate code, channels, sample size. */
  readonly key: number;
}

function frameHeader(b: Uint8Array, i: number): FrameHeader | null {
  if (b[i] !== 0xff || (b[i + 1] & 0xfe) !== 0xf8) return null;
  const sizeCode = b[i + 2] >> 4;
  const rateCode = b[i + 2] & 0x0f;
  const channelCode = b[i + 3] >> 4;
  const bitsCode = (b[i + 3] >> 1) & 7;
  if (sizeCode === 0 || rateCode === 15 || channelCode > 10 || bitsCode === 3 || (b[i + 3] & 1) !== 0) return null;
  // The coded number: UTF-8's scheme stretched to 36 bits.
  let at = i + 4;
  const lead = b[at++];
  let extra = 0;
  while (extra < 7 && lead & (0x80 >> extra)) extra++;
  if (extra === 1 || extra === 7) return null;
  let number = extra === 0 ? lead : lead & (0x7f >> extra);
  for (let k = 1; k < extra; k++) {
    const next = b[at++];
    if ((next & 0xc0) !== 0x80) return null;
    number = number * 64 + (next & 0x3f);
  }
  let blockSize = sizeCode === 1 ? 192 : sizeCode <= 5 ? 576 << (sizeCode - 2) : sizeCode >= 8 ? 256 << (sizeCode - 8) : 0;
  if (sizeCode === 6) blockSize = b[at++] + 1;
  else if (sizeCode === 7) {
    blockSize = ((b[at] << 8) | b[at + 1]) + 1;
    at += 2;
  }
  if (rateCode === 12) at += 1;
  else if (rateCode === 13 || rateCode === 14) at += 2;
  let crc = 0;
  for (let k = i; k < at; k++) crc = CRC8[crc ^ b[k]];
  if (crc !== b[at]) return null;
  // Stereo frames switch between left/side, mid/side…: the key holds the channel count.
  const channels = channelCode <= 7 ? channelCode + 1 : 2;
  return { number, blockSize, key: ((b[i + 1] & 1) << 16) | (rateCode << 8) | (channels << 4) | bitsCode };
}

export class FlacScanner implements Scanner {
  /** Metadata still to read: 'magic', then block headers, then frames. */
  private stage: 'magic' | 'block' | 'frames' = 'magic';
  private skipLeft = 0;
  private rateHz = 0;
  private maxBlock = 0;
  private maxFrameBytes = 0;
  private key = -1;
  private lastNumber = -1;
  private samples = 0;
  private lastBlock = 0;
  private validBytes = 0;
  /** Bytes since the last accepted header (its frame's size once the next is found). */
  private sinceHeader = -1;

  scan(b: Uint8Array, from: number, final: boolean): number {
    let i = from;
    const skip = Math.min(this.skipLeft, b.length - i);
    this.skipLeft -= skip;
    this.validBytes += skip;
    i += skip;
    while (this.stage !== 'frames' && this.skipLeft === 0) {
      const need = this.stage === 'magic' ? 4 : 4 + 34;
      if (i + need > b.length && !final) return i;
      if (i + 4 > b.length) return b.length;
      if (this.stage === 'magic') {
        if (b[i] !== 0x66 || b[i + 1] !== 0x4c || b[i + 2] !== 0x61 || b[i + 3] !== 0x43) return b.length; // not "fLaC"
        this.stage = 'block';
        this.validBytes += 4;
        i += 4;
        continue;
      }
      const length = (b[i + 1] << 16) | (b[i + 2] << 8) | b[i + 3];
      if ((b[i] & 0x7f) === 0 && i + 4 + 34 <= b.length) this.streamInfo(b, i + 4);
      if (b[i] & 0x80) this.stage = 'frames';
      const inBuffer = Math.min(4 + length, b.length - i);
      this.skipLeft = 4 + length - inBuffer;
      this.validBytes += inBuffer;
      i += inBuffer;
    }
    if (this.stage !== 'frames' || this.skipLeft > 0) return b.length;
    for (; i + HEADER_MAX <= b.length || (final && i + 6 <= b.length); i++) {
      if (this.sinceHeader >= 0) this.sinceHeader++;
      const header = b[i] === 0xff ? frameHeader(b, i) : null;
      if (header && this.accepts(header)) this.accept(header);
    }
    if (final) this.closeFrame(b.length - i);
    return final ? b.length : i;
  }

  private streamInfo(b: Uint8Array, at: number): void {
    this.maxBlock = (b[at + 2] << 8) | b[at + 3];
    const maxFrame = (b[at + 7] << 16) | (b[at + 8] << 8) | b[at + 9];
    this.rateHz = (b[at + 10] << 12) | (b[at + 11] << 4) | (b[at + 12] >> 4);
    const channels = ((b[at + 12] >> 1) & 7) + 1;
    const bits = (((b[at + 12] & 1) << 4) | (b[at + 13] >> 4)) + 1;
    // Unknown (0): a frame is at most its samples stored verbatim, plus headers.
    this.maxFrameBytes = maxFrame > 0 ? maxFrame : Math.ceil((this.maxBlock * channels * bits) / 8) + 64 * channels;
  }

  private accepts(header: FrameHeader): boolean {
    if (this.key >= 0 && header.key !== this.key) return false;
    if (this.maxBlock > 0 && header.blockSize > this.maxBlock) return false;
    if (this.lastNumber < 0) return header.number === 0;
    // Numbers only go forward, and by no more than the frames that fit in the bytes since.
    const fixed = (header.key >> 16) === 0;
    const step = fixed ? 1 : this.maxBlock || header.blockSize;
    const reach = this.lastNumber + step * (1 + Math.floor(this.sinceHeader / 16));
    return header.number > this.lastNumber && header.number <= reach;
  }

  private accept(header: FrameHeader): void {
    this.closeFrame(0);
    this.key = header.key;
    this.lastNumber = header.number;
    this.samples += header.blockSize;
    this.lastBlock = header.blockSize;
    this.sinceHeader = 0;
  }

  /** The frame that ended here: its bytes count if it is no longer than a frame can be. */
  private closeFrame(tailBytes: number): void {
    const size = this.sinceHeader + tailBytes;
    if (this.sinceHeader >= 0 && size <= this.maxFrameBytes) this.validBytes += size;
  }

  result(totalBytes: number): StreamCensus {
    const rate = this.rateHz;
    return { format: 'FLAC', totalBytes, validBytes: this.validBytes, impliedSeconds: rate > 0 ? this.samples / rate : null, lastFrameSeconds: rate > 0 ? this.lastBlock / rate : 0 };
  }
}
