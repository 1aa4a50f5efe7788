// How much of a compressed file is what its container says it is, from the bytes alone,
// before or beside the decoder: MP3 frames whose header chains on to the next frame's,
// Ogg pages whose CRC-32 holds, FLAC frames whose header CRC-8 holds (flac-census.ts). Decoders skip what they cannot read (or, like mpg123,
// "decode" noise out of random bytes that happen to look like frame headers), so the
// decoded length alone cannot tell a damaged file from a short one; this census can.
// Incremental (Node feeds the file as it streams), exact for any chunking.
import { FlacScanner } from './flac-census.ts';
import type { AudioContainer } from './sniff.ts';

export interface StreamCensus {
  readonly format: 'MP3' | 'Ogg' | 'FLAC';
  /** Bytes examined (after a leading ID3v2 tag). */
  readonly totalBytes: number;
  /** Of those, the bytes inside frames (pages) the container's own checks accept. */
  readonly validBytes: number;
  /** Audio the valid frames (pages) hold, seconds; null where they do not say. */
  readonly impliedSeconds: number | null;
  /** The last frame's length: a file cut inside it loses that much to truncation, not damage. */
  readonly lastFrameSeconds: number;
}

export interface Scanner {
  /** Scans buf from `from`; returns where it stopped (more bytes needed past there unless `final`). */
  scan(buf: Uint8Array, from: number, final: boolean): number;
  result(totalBytes: number): StreamCensus | null;
}

/** MPEG-1 / MPEG-2 / MPEG-2.5 Layer III, by bitrate index (kbit/s). */
const KBPS_V1 = [0, 32, 40, 48, 56, 64, 80, 96, 112, 128, 160, 192, 224, 256, 320];
const KBPS_V2 = [0, 8, 16, 24, 32, 40, 48, 56, 64, 80, 96, 112, 128, 144, 160];
const RATES: Record<number, readonly number[]> = { 3: [44100, 48000, 32000], 2: [22050, 24000, 16000], 0: [11025, 12000, 8000] };
/** Longest Layer III frame (MPEG-1, 320 kbit/s at 32 kHz, padded) plus the next header. */
const MP3_LOOKAHEAD = 1441 + 4;

export interface Mp3Header {
  /** The bits every frame of one stream shares (version, layer, sample rate). */
  readonly key: number;
  readonly lengthBytes: number;
  readonly samples: number;
  readonly rateHz: number;
}

export function mp3Header(b: Uint8Array, i: number): Mp3Header | null {
  if (b[i] !== 0xff || (b[i + 1] & 0xe0) !== 0xe0) return null;
  const version = (b[i + 1] >> 3) & 3;
  const layer = (b[i + 1] >> 1) & 3;
  const bitrate = b[i + 2] >> 4;
  const rateIndex = (b[i + 2] >> 2) & 3;
  if (version === 1 || layer !== 1 || bitrate === 0 || bitrate === 15 || rateIndex === 3) return null;
  const rateHz = RATES[version][rateIndex];
  const v1 = version === 3;
  const kbps = (v1 ? KBPS_V1 : KBPS_V2)[bitrate];
  const padding = (b[i + 2] >> 1) & 1;
  const lengthBytes = Math.floor(((v1 ? 144 : 72) * kbps * 1000) / rateHz) + padding;
  return { key: (b[i + 1] << 8) | (b[i + 2] & 0x0c), lengthBytes, samples: v1 ? 1152 : 576, rateHz };
}

export function id3v2Bytes(b: Uint8Array): number {
  if (b.length < 10 || b[0] !== 0x49 || b[1] !== 0x44 || b[2] !== 0x33) return 0;
  // A real tag: version 2.2–2.4, and 7-bit ("synchsafe") size bytes.
  if (b[3] < 2 || b[3] > 4 || b[4] === 0xff || (b[6] | b[7] | b[8] | b[9]) & 0x80) return 0;
  return 10 + ((b[6] & 0x7f) << 21) + ((b[7] & 0x7f) << 14) + ((b[8] & 0x7f) << 7) + (b[9] & 0x7f) + (b[5] & 0x10 ? 10 : 0);
}

/** Frames count when their header chains on to a next header of the same stream (or the end). */
class Mp3Scanner implements Scanner {
  private key = -1;
  private frames = 0;
  private validBytes = 0;
  private samples = 0;
  private rateHz = 0;
  /** Bytes of a tag inside or after the audio still to pass over. */
  private tagLeft = 0;

  scan(b: Uint8Array, from: number, final: boolean): number {
    let i = from + this.passTag(b.length - from);
    while (i + 4 <= b.length) {
      if (!final && i + MP3_LOOKAHEAD > b.length) return i;
      const tag = b[i] === 0x49 && b[i + 1] === 0x44 && b[i + 2] === 0x33 ? id3v2Bytes(b.subarray(i)) : b[i] === 0x54 && b[i + 1] === 0x41 && b[i + 2] === 0x47 && b.length - i === 128 ? 128 : 0;
      if (tag > 0) {
        // Tags (ID3v2 appended or between streams, ID3v1 at the end) are metadata, not damage.
        this.tagLeft = tag;
        i += this.passTag(b.length - i);
        continue;
      }
      const header = mp3Header(b, i);
      if (!header || (this.key >= 0 && header.key !== this.key)) {
        i++;
        continue;
      }
      const next = i + header.lengthBytes;
      if (final && next > b.length && header.key === this.key) {
        // A file cut inside its last frame: truncated there, not damaged.
        this.validBytes += b.length - i;
        return b.length;
      }
      // The last frame of the file has no successor: it counts if it is whole.
      const chains = next + 4 <= b.length ? mp3Header(b, next)?.key === header.key : final && next <= b.length;
      if (!chains) {
        i++;
        continue;
      }
      this.key = header.key;
      this.rateHz = header.rateHz;
      this.frames++;
      this.samples += header.samples;
      this.validBytes += header.lengthBytes;
      i = next;
    }
    return final ? b.length : i;
  }

  private passTag(available: number): number {
    const passed = Math.min(this.tagLeft, available);
    this.tagLeft -= passed;
    this.validBytes += passed;
    return passed;
  }

  result(totalBytes: number): StreamCensus {
    const perFrame = this.frames > 0 && this.rateHz > 0 ? this.samples / this.frames / this.rateHz : 0;
    return { format: 'MP3', totalBytes, validBytes: this.validBytes, impliedSeconds: this.rateHz > 0 ? this.samples / this.rateHz : 0, lastFrameSeconds: perFrame };
  }
}

const CRC_TABLE = (() => {
  const table = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n << 24;
    for (let k = 0; k < 8; k++) c = c & 0x80000000 ? (c << 1) ^ 0x04c11db7 : c << 1;
    table[n] = c >>> 0;
  }
  return table;
})();

/** Ogg's CRC-32 (polynomial 0x04c11db7, unreflected, initial 0) with the CRC field read as 0. */
function oggPageCrc(b: Uint8Array, start: number, length: number): number {
  let crc = 0;
  for (let k = 0; k < length; k++) {
    const byte = k >= 22 && k < 26 ? 0 : b[start + k];
    crc = ((crc << 8) ^ CRC_TABLE[((crc >>> 24) ^ byte) & 0xff]) >>> 0;
  }
  return crc;
}

/** Largest Ogg page: 27-byte header, 255 lacing values, 255 × 255 body bytes. */
const OGG_MAX_PAGE = 27 + 255 + 255 * 255;

/** Pages count when their CRC holds; the first stream's last granule position gives its length. */
class OggScanner implements Scanner {
  private serial: number | null = null;
  private rateHz = 0;
  private preSkip = 0;
  private lastGranule = -1;
  private validBytes = 0;

  scan(b: Uint8Array, from: number, final: boolean): number {
    let i = from;
    while (i + 27 <= b.length) {
      if (!final && i + OGG_MAX_PAGE > b.length) return i;
      if (b[i] !== 0x4f || b[i + 1] !== 0x67 || b[i + 2] !== 0x67 || b[i + 3] !== 0x53 || b[i + 4] !== 0) {
        i++;
        continue;
      }
      const segments = b[i + 26];
      let length = 27 + segments;
      for (let s = 0; s < segments && i + 27 + s < b.length; s++) length += b[i + 27 + s];
      if (i + length > b.length) {
        // A file cut inside a page, after valid ones: truncated there, not damaged.
        if (this.validBytes > 0) this.validBytes += b.length - i;
        return b.length;
      }
      const view = new DataView(b.buffer, b.byteOffset + i, 27);
      if (oggPageCrc(b, i, length) !== view.getUint32(22, true)) {
        i++;
        continue;
      }
      this.page(b, i, 27 + segments, view);
      this.validBytes += length;
      i += length;
    }
    return final ? b.length : i;
  }

  private page(b: Uint8Array, start: number, bodyAt: number, view: DataView): void {
    const serial = view.getUint32(14, true);
    if (this.serial === null) {
      this.serial = serial;
      const body = start + bodyAt;
      const text = String.fromCharCode(...b.subarray(body, body + 8));
      const head = new DataView(b.buffer, b.byteOffset + body, Math.min(20, b.length - body));
      if (text.startsWith('\x01vorbis') && head.byteLength >= 16) this.rateHz = head.getUint32(12, true);
      else if (text === 'OpusHead' && head.byteLength >= 12) {
        this.rateHz = 48000;
        this.preSkip = head.getUint16(10, true);
      }
    }
    if (serial !== this.serial) return;
    const granule = view.getUint32(6, true) + view.getUint32(10, true) * 2 ** 32;
    // All ones: no packet ends on this page.
    if (view.getUint32(6, true) !== 0xffffffff || view.getUint32(10, true) !== 0xffffffff) this.lastGranule = Math.max(this.lastGranule, granule);
  }

  result(totalBytes: number): StreamCensus {
    const implied = this.rateHz > 0 && this.lastGranule >= 0 ? Math.max(0, this.lastGranule - this.preSkip) / this.rateHz : null;
    // Only whole pages count towards the length: nothing of a cut last page is expected.
    return { format: 'Ogg', totalBytes, validBytes: this.validBytes, impliedSeconds: implied, lastFrameSeconds: 0 };
  }
}

/** Feed a file's bytes in order (any chunking) with push(); finish() gives the census. */
export class StreamCensusBuilder {
  private readonly scanner: Scanner | null;
  private carry: Uint8Array = new Uint8Array(0);
  /** Bytes of a leading ID3v2 tag still to drop; null until the first 10 bytes are seen. */
  private skip: number | null = null;
  private pushed = 0;
  private skipped = 0;

  constructor(container: AudioContainer) {
    this.scanner = container === 'mp3' ? new Mp3Scanner() : container === 'oga' || container === 'opus' ? new OggScanner() : container === 'flac' ? new FlacScanner() : null;
  }

  push(chunk: Uint8Array): void {
    if (!this.scanner || chunk.length === 0) return;
    this.pushed += chunk.length;
    let bytes = this.joined(chunk);
    if (this.skip === null) {
      if (bytes.length < 10) {
        this.carry = bytes.slice();
        return;
      }
      this.skip = this.scanner instanceof Mp3Scanner ? id3v2Bytes(bytes) : 0;
    }
    if (this.skip > 0) {
      const dropped = Math.min(this.skip, bytes.length);
      this.skip -= dropped;
      this.skipped += dropped;
      bytes = bytes.subarray(dropped);
    }
    this.carry = bytes.slice(this.scanner.scan(bytes, 0, false));
  }

  finish(): StreamCensus | null {
    if (!this.scanner) return null;
    this.scanner.scan(this.carry, 0, true);
    this.carry = new Uint8Array(0);
    return this.scanner.result(this.pushed - this.skipped);
  }

  private joined(chunk: Uint8Array): Uint8Array {
    if (this.carry.length === 0) return chunk;
    const out = new Uint8Array(this.carry.length + chunk.length);
    out.set(this.carry);
    out.set(chunk, this.carry.length);
    return out;
  }
}

/** The census of a whole file in memory (the browser's path). */
export function censusOf(container: AudioContainer, bytes: Uint8Array): StreamCensus | null {
  const builder = new StreamCensusBuilder(container);
  builder.push(bytes);
  return builder.finish();
}
