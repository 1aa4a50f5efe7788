// Gapless MP3: prepends the Xing/Info + LAME tag frame that LAME's command line writes and
// wasm-media-encoders leaves out. Without it every decoder returns the signal 1105 samples
// (25 ms at 44.1 kHz) late and a frame too long, which would shift the songs' beat ground
// truth. With it, decoders that read the tag (FFmpeg, so Chromium's decodeAudioData;
// mpg123) trim the encoder delay and the end padding and give back exactly the input.
// Layout: the Xing header (Gabriel Bouvigne) and the LAME tag rev 0 (Mark Taylor, LAME's
// VbrTag.c), fields big-endian, CRC-16 with the 0x8005 polynomial (CRC-16/ARC).

/** LAME's own delay before the first input sample (ENCDELAY); decoders add 529 of theirs. */
export const LAME_ENCODER_DELAY_SAMPLES = 576;

interface FrameHeader {
  /** 1 = MPEG-1, 2 = MPEG-2, 2.5 = MPEG-2.5 */
  version: 1 | 2 | 2.5;
  bitrateIndex: number;
  sampleRateHz: number;
  channelCount: 1 | 2;
  frameBytes: number;
  samplesPerFrame: number;
}

const BITRATES_KBPS: Record<'v1' | 'v2', readonly number[]> = {
  v1: [0, 32, 40, 48, 56, 64, 80, 96, 112, 128, 160, 192, 224, 256, 320],
  v2: [0, 8, 16, 24, 32, 40, 48, 56, 64, 80, 96, 112, 128, 144, 160],
};
const SAMPLE_RATES_HZ: Record<string, readonly number[]> = {
  '1': [44100, 48000, 32000],
  '2': [22050, 24000, 16000],
  '2.5': [11025, 12000, 8000],
};

function frameBytesFor(version: FrameHeader['version'], bitrateIndex: number, sampleRateHz: number, padding: number): number {
  const kbps = BITRATES_KBPS[version === 1 ? 'v1' : 'v2'][bitrateIndex];
  const coefficient = version === 1 ? 144 : 72;
  return Math.floor((coefficient * kbps * 1000) / sampleRateHz) + padding;
}

/** Parses a Layer III frame header at `offset`, or returns null if none is there. */
function parseHeader(bytes: Uint8Array, offset: number): FrameHeader | null {
  if (offset + 4 > bytes.length || bytes[offset] !== 0xff || (bytes[offset + 1] & 0xe0) !== 0xe0) return null;
  const versionBits = (bytes[offset + 1] >> 3) & 3;
  const layerBits = (bytes[offset + 1] >> 1) & 3;
  if (versionBits === 1 || layerBits !== 1) return null;
  const version = versionBits === 3 ? 1 : versionBits === 2 ? 2 : 2.5;
  const bitrateIndex = bytes[offset + 2] >> 4;
  const rateIndex = (bytes[offset + 2] >> 2) & 3;
  if (bitrateIndex === 0 || bitrateIndex === 15 || rateIndex === 3) return null;
  const sampleRateHz = SAMPLE_RATES_HZ[String(version)][rateIndex];
  const padding = (bytes[offset + 2] >> 1) & 1;
  const channelCount = bytes[offset + 3] >> 6 === 3 ? 1 : 2;
  return {
    version,
    bitrateIndex,
    sampleRateHz,
    channelCount,
    frameBytes: frameBytesFor(version, bitrateIndex, sampleRateHz, padding),
    samplesPerFrame: version === 1 ? 1152 : 576,
  };
}

let crcTable: Uint16Array | null = null;

/** CRC-16/ARC (reflected 0x8005, init 0), as LAME's tag and music CRCs. */
export function crc16Arc(bytes: Uint8Array, crc = 0): number {
  if (!crcTable) {
    crcTable = new Uint16Array(256);
    for (let i = 0; i < 256; i++) {
      let c = i;
      for (let k = 0; k < 8; k++) c = c & 1 ? (c >>> 1) ^ 0xa001 : c >>> 1;
      crcTable[i] = c;
    }
  }
  for (let i = 0; i < bytes.length; i++) crc = (crc >>> 8) ^ crcTable[(crc ^ bytes[i]) & 0xff];
  return crc;
}

export interface InfoTagInput {
  /** Input samples per channel that went into the encoder. */
  sampleCount: number;
  /** Constant bitrate (an "Info" tag) or variable (a "Xing" tag). */
  isVbr: boolean;
}

/** Returns `mp3` (LAME's raw frames, no ID3) with a Xing/Info + LAME tag frame in front. */
export function withLameInfoTag(mp3: Uint8Array, input: InfoTagInput): Uint8Array {
  const frameOffsets: number[] = [];
  let first: FrameHeader | null = null;
  let samplesPerFrame = 0;
  for (let offset = 0; offset < mp3.length; ) {
    const header = parseHeader(mp3, offset);
    if (!header) throw new Error(`MP3 stream has no frame header at byte ${offset} of ${mp3.length}`);
    first ??= header;
    samplesPerFrame = header.samplesPerFrame;
    frameOffsets.push(offset);
    offset += header.frameBytes;
  }
  if (!first) throw new Error('MP3 stream is empty');
  const sideInfoBytes = first.version === 1 ? (first.channelCount === 1 ? 17 : 32) : first.channelCount === 1 ? 9 : 17;
  const tagStart = 4 + sideInfoBytes;
  const needed = tagStart + 156;
  // The tag frame uses the stream's own bitrate where it fits (decoders guess CBR rates from it).
  let bitrateIndex = first.bitrateIndex;
  while (frameBytesFor(first.version, bitrateIndex, first.sampleRateHz, 0) < needed) bitrateIndex++;
  const tagFrameBytes = frameBytesFor(first.version, bitrateIndex, first.sampleRateHz, 0);
  const frame = new Uint8Array(tagFrameBytes);
  frame[0] = 0xff;
  frame[1] = mp3[1] | 1; // same version and layer, no CRC protection
  frame[2] = (bitrateIndex << 4) | (mp3[2] & 0x0c); // same sample rate, no padding
  frame[3] = mp3[3];
  const view = new DataView(frame.buffer);
  const totalBytes = tagFrameBytes + mp3.length;
  const frameCount = frameOffsets.length;
  frame.set(new TextEncoder().encode(input.isVbr ? 'Xing' : 'Info'), tagStart);
  view.setUint32(tagStart + 4, 0x0f, false); // frames, bytes, TOC and quality present
  view.setUint32(tagStart + 8, frameCount, false);
  view.setUint32(tagStart + 12, totalBytes, false);
  for (let i = 0; i < 100; i++) {
    const frameAt = frameOffsets[Math.min(frameCount - 1, Math.floor((i * frameCount) / 100))];
    frame[tagStart + 16 + i] = Math.min(255, Math.floor((256 * (tagFrameBytes + frameAt)) / totalBytes));
  }
  view.setUint32(tagStart + 116, input.isVbr ? 40 : 100, false); // LAME's quality indicator
  const lame = tagStart + 120;
  frame.set(new TextEncoder().encode('LAME3.100'), lame);
  frame[lame + 9] = input.isVbr ? 0x04 : 0x01; // tag revision 0; VBR method: mtrh or CBR
  frame[lame + 10] = 0; // low-pass unknown
  const kbps = BITRATES_KBPS[first.version === 1 ? 'v1' : 'v2'][first.bitrateIndex];
  frame[lame + 20] = Math.min(255, kbps);
  const padding = frameCount * samplesPerFrame - LAME_ENCODER_DELAY_SAMPLES - input.sampleCount;
  if (padding < 0 || padding > 0xfff) {
    throw new Error(`MP3 stream holds ${frameCount} frames, too few or many for ${input.sampleCount} samples`);
  }
  frame[lame + 21] = LAME_ENCODER_DELAY_SAMPLES >> 4;
  frame[lame + 22] = ((LAME_ENCODER_DELAY_SAMPLES & 0xf) << 4) | (padding >> 8);
  frame[lame + 23] = padding & 0xff;
  const rate = first.sampleRateHz;
  frame[lame + 24] = (rate <= 32000 ? 0 : rate === 44100 ? 1 : rate === 48000 ? 2 : 3) << 6;
  view.setUint32(lame + 28, totalBytes, false);
  view.setUint16(lame + 32, crc16Arc(mp3), false);
  view.setUint16(lame + 34, crc16Arc(frame.subarray(0, lame + 34)), false);
  const out = new Uint8Array(totalBytes);
  out.set(frame, 0);
  out.set(mp3, tagFrameBytes);
  return out;
}
