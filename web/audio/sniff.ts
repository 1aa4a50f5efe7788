// What kind of audio file a byte buffer holds, from its first bytes, and (for the
// formats the browser decodes at their own rate) its sample rate. The browser path needs
// the rate before decoding: decodeAudioData resamples to its context's rate, so the
// context is created at the file's own rate and our resampler does the conversion.

export type AudioContainer = 'mp3' | 'wav' | 'flac' | 'oga' | 'opus' | 'aiff' | 'm4a' | 'webm' | 'caf' | 'qoa';

function ascii(bytes: Uint8Array, offset: number, length: number): string {
  let s = '';
  for (let i = 0; i < length && offset + i < bytes.length; i++) s += String.fromCharCode(bytes[offset + i]);
  return s;
}

function id3v2Size(bytes: Uint8Array): number {
  if (ascii(bytes, 0, 3) !== 'ID3' || bytes.length < 10) return 0;
  const size = ((bytes[6] & 0x7f) << 21) | ((bytes[7] & 0x7f) << 14) | ((bytes[8] & 0x7f) << 7) | (bytes[9] & 0x7f);
  return 10 + size + (bytes[5] & 0x10 ? 10 : 0);
}

const MP3_RATES: Record<number, readonly number[]> = {
  3: [44100, 48000, 32000], // MPEG-1
  2: [22050, 24000, 16000], // MPEG-2
  0: [11025, 12000, 8000], // MPEG-2.5
};

/** Layer III bitrates, kbit/s, by bitrate index: MPEG-1, then MPEG-2/2.5. */
const MP3_L3_KBPS = {
  mpeg1: [0, 32, 40, 48, 56, 64, 80, 96, 112, 128, 160, 192, 224, 256, 320],
  mpeg2: [0, 8, 16, 24, 32, 40, 48, 56, 64, 80, 96, 112, 128, 144, 160],
} as const;

interface Mp3Frame {
  sampleRateHz: number;
  /** 0 when not Layer III (no estimate). */
  kbps: number;
}

/** The first valid MPEG audio frame header at or after `from`, or null. */
function mp3Frame(bytes: Uint8Array, from: number): Mp3Frame | null {
  const end = Math.min(bytes.length - 4, from + 65536);
  for (let i = from; i < end; i++) {
    if (bytes[i] !== 0xff || (bytes[i + 1] & 0xe0) !== 0xe0) continue;
    const version = (bytes[i + 1] >> 3) & 3;
    const layer = (bytes[i + 1] >> 1) & 3;
    const bitrate = bytes[i + 2] >> 4;
    const rateIndex = (bytes[i + 2] >> 2) & 3;
    if (version === 1 || layer === 0 || bitrate === 0 || bitrate === 15 || rateIndex === 3) continue;
    const table = version === 3 ? MP3_L3_KBPS.mpeg1 : MP3_L3_KBPS.mpeg2;
    return { sampleRateHz: MP3_RATES[version][rateIndex], kbps: layer === 1 ? table[bitrate] : 0 };
  }
  return null;
}

function mp3SampleRate(bytes: Uint8Array, from: number): number {
  return mp3Frame(bytes, from)?.sampleRateHz ?? 0;
}

export function sniffContainer(bytes: Uint8Array): AudioContainer | null {
  const head4 = ascii(bytes, 0, 4);
  if (head4 === 'RIFF' && ascii(bytes, 8, 4) === 'WAVE') return 'wav';
  if (head4 === 'fLaC') return 'flac';
  if (head4 === 'OggS') {
    const head = ascii(bytes, 0, Math.min(bytes.length, 128));
    if (head.includes('OpusHead')) return 'opus';
    if (head.includes('vorbis')) return 'oga';
    if (head.includes('FLAC')) return 'flac';
    return 'oga';
  }
  if (head4 === 'FORM' && (ascii(bytes, 8, 4) === 'AIFF' || ascii(bytes, 8, 4) === 'AIFC')) return 'aiff';
  if (ascii(bytes, 4, 4) === 'ftyp') return 'm4a';
  if (bytes[0] === 0x1a && bytes[1] === 0x45 && bytes[2] === 0xdf && bytes[3] === 0xa3) return 'webm';
  if (head4 === 'caff') return 'caf';
  if (head4 === 'qoaf') return 'qoa';
  const skip = id3v2Size(bytes);
  if (skip > 0) return 'mp3';
  if (bytes.length >= 4 && mp3SampleRate(bytes, 0) > 0 && bytes[0] === 0xff) return 'mp3';
  return null;
}

/** The file's own sample rate where the header says it plainly; null when unknown. */
export function sniffSampleRateHz(bytes: Uint8Array): number | null {
  const container = sniffContainer(bytes);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  switch (container) {
    case 'wav': {
      for (let offset = 12; offset + 8 <= bytes.length; ) {
        const id = ascii(bytes, offset, 4);
        const size = view.getUint32(offset + 4, true);
        if (id === 'fmt ' && offset + 16 <= bytes.length) return view.getUint32(offset + 12, true);
        offset += 8 + size + (size & 1);
      }
      return null;
    }
    case 'flac':
      // STREAMINFO follows "fLaC" + 4-byte block header; the rate is its bits 80..99.
      if (bytes.length < 21 || ascii(bytes, 0, 4) !== 'fLaC') return null;
      return (bytes[18] << 12) | (bytes[19] << 4) | (bytes[20] >> 4);
    case 'oga': {
      const head = ascii(bytes, 0, Math.min(bytes.length, 256));
      const at = head.indexOf('\x01vorbis');
      if (at < 0 || at + 16 > bytes.length) return null;
      return view.getUint32(at + 12, true);
    }
    case 'opus':
      return 48000; // Opus always decodes at 48 kHz
    case 'mp3': {
      const rate = mp3SampleRate(bytes, id3v2Size(bytes));
      return rate > 0 ? rate : null;
    }
    default:
      return null;
  }
}

/**
 * Samples per channel the header promises (WAV: data chunk bytes / block align; FLAC:
 * STREAMINFO total samples), or null where the format does not say (or says 0: unknown).
 */
export function declaredSampleCount(bytes: Uint8Array): number | null {
  const container = sniffContainer(bytes);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (container === 'wav') {
    let blockAlign = 0;
    for (let offset = 12; offset + 8 <= bytes.length; ) {
      const id = ascii(bytes, offset, 4);
      const size = view.getUint32(offset + 4, true);
      if (id === 'fmt ' && offset + 22 <= bytes.length) blockAlign = view.getUint16(offset + 8 + 12, true);
      if (id === 'data') return blockAlign > 0 && size !== 0xffffffff ? Math.floor(size / blockAlign) : null;
      offset += 8 + size + (size & 1);
    }
    return null;
  }
  if (container === 'flac' && bytes.length >= 26 && ascii(bytes, 0, 4) === 'fLaC') {
    const total = (bytes[21] & 0x0f) * 2 ** 32 + view.getUint32(22, false);
    return total > 0 ? total : null;
  }
  return null;
}

/** Containers whose codec is lossy: their bitrate is bounded, which exposes undecodable bodies. */
export function isLossy(container: AudioContainer): boolean {
  return container === 'mp3' || container === 'oga' || container === 'opus' || container === 'm4a' || container === 'webm';
}

/**
 * Duration the file will decode to, from its header, before decoding (the browser decodes
 * a whole file into memory, so a 10-hour file must be refused first). Exact for WAV and
 * FLAC; for MP3 from the first frame's bitrate, for Ogg Vorbis from the nominal bitrate
 * (VBR files: an estimate). Null where the header does not tell.
 */
export function estimateDurationSeconds(head: Uint8Array, fileBytes: number): number | null {
  const container = sniffContainer(head);
  const rate = sniffSampleRateHz(head);
  if (container === 'wav' || container === 'flac') {
    const samples = declaredSampleCount(head);
    return samples !== null && rate ? samples / rate : null;
  }
  if (container === 'mp3') {
    const skip = id3v2Size(head);
    const frame = mp3Frame(head, skip);
    return frame && frame.kbps > 0 ? ((fileBytes - skip) * 8) / (frame.kbps * 1000) : null;
  }
  if (container === 'oga') {
    const at = ascii(head, 0, Math.min(head.length, 256)).indexOf('\x01vorbis');
    if (at < 0 || at + 24 > head.length) return null;
    const nominal = new DataView(head.buffer, head.byteOffset, head.byteLength).getInt32(at + 20, true);
    return nominal > 0 ? (fileBytes * 8) / nominal : null;
  }
  return null;
}
