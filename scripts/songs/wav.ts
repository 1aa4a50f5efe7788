// WAV (RIFF) writer and reader for test fixtures and the songs script.
//
//   encodeWav(channels, sampleRateHz, { format: 'pcm16' | 'float32' }) -> Uint8Array
//   decodeWav(bytes) -> { channels: Float32Array[], sampleRateHz, bitsPerSample, isFloat }
//
// 1..6 channels, 8 kHz..192 kHz. PCM16 is not dithered (tests want exact values):
// samples are clipped to [−1, 1] and rounded, 1.0 → 32767; the reader divides by 32768. More than two channels (or
// float32) get WAVE_FORMAT_EXTENSIBLE with the standard speaker mask, as decoders expect.

export type WavFormat = 'pcm16' | 'float32';

export interface WavOptions {
  format?: WavFormat;
}

export interface DecodedWav {
  channels: Float32Array[];
  sampleRateHz: number;
  bitsPerSample: number;
  isFloat: boolean;
}

const SPEAKER_MASKS = [0x4, 0x3, 0x7, 0x33, 0x37, 0x3f]; // mono, stereo, 3.0, quad, 5.0, 5.1
const KSDATAFORMAT_TAIL = [0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xaa, 0x00, 0x38, 0x9b, 0x71];

/** Checks channel count, equal lengths and rate; shared by every encoder here. */
export function checkChannels(channels: readonly Float32Array[], sampleRateHz: number, maxChannels = 6): number {
  if (channels.length < 1 || channels.length > maxChannels) {
    throw new Error(`expected 1..${maxChannels} channels, got ${channels.length}`);
  }
  const length = channels[0].length;
  if (channels.some((c) => c.length !== length)) {
    throw new Error(`all channels must have the same length; got ${channels.map((c) => c.length).join(', ')}`);
  }
  if (!Number.isInteger(sampleRateHz) || sampleRateHz < 8000 || sampleRateHz > 192000) {
    throw new Error(`sampleRateHz must be an integer 8000..192000, got ${sampleRateHz}`);
  }
  return length;
}

export function encodeWav(channels: readonly Float32Array[], sampleRateHz: number, options: WavOptions = {}): Uint8Array {
  const format = options.format ?? 'pcm16';
  const frames = checkChannels(channels, sampleRateHz);
  const channelCount = channels.length;
  const bytesPerSample = format === 'pcm16' ? 2 : 4;
  const extensible = channelCount > 2 || format === 'float32';
  const fmtSize = extensible ? 40 : 16;
  const dataSize = frames * channelCount * bytesPerSample;
  const bytes = new Uint8Array(12 + 8 + fmtSize + 8 + dataSize + (dataSize % 2));
  const view = new DataView(bytes.buffer);
  const ascii = (offset: number, text: string): void => {
    for (let i = 0; i < text.length; i++) bytes[offset + i] = text.charCodeAt(i);
  };
  ascii(0, 'RIFF');
  view.setUint32(4, bytes.length - 8, true);
  ascii(8, 'WAVE');
  ascii(12, 'fmt ');
  view.setUint32(16, fmtSize, true);
  const formatTag = format === 'pcm16' ? 1 : 3;
  view.setUint16(20, extensible ? 0xfffe : formatTag, true);
  view.setUint16(22, channelCount, true);
  view.setUint32(24, sampleRateHz, true);
  view.setUint32(28, sampleRateHz * channelCount * bytesPerSample, true);
  view.setUint16(32, channelCount * bytesPerSample, true);
  view.setUint16(34, bytesPerSample * 8, true);
  if (extensible) {
    view.setUint16(36, 22, true);
    view.setUint16(38, bytesPerSample * 8, true);
    view.setUint32(40, SPEAKER_MASKS[channelCount - 1], true);
    view.setUint16(44, formatTag, true);
    bytes.set(KSDATAFORMAT_TAIL, 46);
  }
  const dataOffset = 20 + fmtSize;
  ascii(dataOffset, 'data');
  view.setUint32(dataOffset + 4, dataSize, true);
  let offset = dataOffset + 8;
  for (let n = 0; n < frames; n++) {
    for (let c = 0; c < channelCount; c++) {
      const x = channels[c][n];
      if (format === 'pcm16') {
        const clipped = x > 1 ? 1 : x < -1 ? -1 : x;
        view.setInt16(offset, Math.round(clipped * 32767), true);
      } else {
        view.setFloat32(offset, x, true);
      }
      offset += bytesPerSample;
    }
  }
  return bytes;
}

/** Reads PCM 8/16/24/32-bit and float32 WAV, plain or extensible; other chunks are skipped. */
export function decodeWav(bytes: Uint8Array): DecodedWav {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const tag = (offset: number): string => String.fromCharCode(...bytes.subarray(offset, offset + 4));
  if (bytes.length < 12 || tag(0) !== 'RIFF' || tag(8) !== 'WAVE') throw new Error('not a WAV file: no RIFF/WAVE header');
  let formatTag = 0;
  let channelCount = 0;
  let sampleRateHz = 0;
  let bitsPerSample = 0;
  let offset = 12;
  while (offset + 8 <= bytes.length) {
    const id = tag(offset);
    const size = view.getUint32(offset + 4, true);
    const body = offset + 8;
    if (id === 'fmt ') {
      formatTag = view.getUint16(body, true);
      channelCount = view.getUint16(body + 2, true);
      sampleRateHz = view.getUint32(body + 4, true);
      bitsPerSample = view.getUint16(body + 14, true);
      if (formatTag === 0xfffe) formatTag = view.getUint16(body + 24, true);
    } else if (id === 'data') {
      if (channelCount === 0) throw new Error('WAV file has its data chunk before its fmt chunk');
      const isFloat = formatTag === 3;
      if (!(formatTag === 1 || (isFloat && bitsPerSample === 32))) {
        throw new Error(`unsupported WAV format tag ${formatTag} with ${bitsPerSample} bits; use PCM or float32`);
      }
      const bytesPerSample = bitsPerSample / 8;
      const available = Math.min(size, bytes.length - body);
      const frames = Math.floor(available / (bytesPerSample * channelCount));
      const channels = Array.from({ length: channelCount }, () => new Float32Array(frames));
      let p = body;
      for (let n = 0; n < frames; n++) {
        for (let c = 0; c < channelCount; c++) {
          let x: number;
          if (isFloat) x = view.getFloat32(p, true);
          else if (bytesPerSample === 2) x = view.getInt16(p, true) / 32768;
          else if (bytesPerSample === 1) x = (bytes[p] - 128) / 128;
          else if (bytesPerSample === 3) x = ((view.getInt8(p + 2) << 16) | (bytes[p + 1] << 8) | bytes[p]) / 8388608;
          else x = view.getInt32(p, true) / 2147483648;
          channels[c][n] = x;
          p += bytesPerSample;
        }
      }
      return { channels, sampleRateHz, bitsPerSample, isFloat };
    }
    offset = body + size + (size % 2);
  }
  throw new Error('WAV file has no data chunk');
}
