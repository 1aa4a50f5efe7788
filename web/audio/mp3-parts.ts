// An MP3 cut into parts the browser can decode one after another, so that the analysis
// starts on the first seconds while the rest is still decoding (decode-parts.ts), with the
// samples the whole file's decodeAudioData gives, bit for bit. Only a clean gapless file
// qualifies: frames chaining from the first to the last, and a Xing/Info frame with a LAME
// (or FFmpeg "Lavc"/"Lavf") tag whose frame count is the stream's own. From that tag the
// decoder's trims are known (FFmpeg, so Chromium: the encoder delay plus the decoder's 529
// samples at the start, the padding less 529 at the end), hence the decoded length before
// decoding. A part after the first starts `warmUpFrames` frames early: an MP3 frame reads
// up to 511 bytes of the frames before it (the bit reservoir) and overlaps the previous
// frame's output, so the decoder needs those frames to reach the state the whole file's
// decode is in; their output is compared with the previous part's last frames (they must be
// equal, or the file is decoded whole) and then dropped. Pure: no browser API here.
import { id3v2Bytes, mp3Header } from './stream-census.ts';

export interface Mp3Part {
  /** Byte range of the file to decode. */
  readonly start: number;
  readonly end: number;
  /** Samples at the start of this part's output that overlap the previous part's (dropped). */
  readonly warmUpSamples: number;
  /**
   * Of those, the last `checkSamples` must equal the previous part's last `checkSamples`
   * (0 for the first part).
   */
  readonly checkSamples: number;
}

export interface Mp3PartPlan {
  readonly sampleRateHz: number;
  readonly channelCount: 1 | 2;
  /** What decoding the whole file gives, per channel. */
  readonly totalSamples: number;
  readonly parts: readonly Mp3Part[];
}

export interface Mp3PartOptions {
  /** Audio of the first part (the analysis starts when it is decoded). */
  readonly firstPartSeconds?: number;
  /** Audio of each later part. */
  readonly partSeconds?: number;
  /** A file with less audio than this is decoded whole. */
  readonly minSeconds?: number;
}

const DEFAULTS: Required<Mp3PartOptions> = { firstPartSeconds: 4, partSeconds: 8, minSeconds: 16 };
/** FFmpeg's mp3 decoder delay, which its demuxer adds to the tag's encoder delay. */
const DECODER_DELAY = 529;
/** Warm-up frames whose output is compared with the previous part's (the last ones of the warm-up). */
const CHECK_FRAMES = 2;
/** Bytes of warm-up before the compared frames: twice the deepest bit reservoir (511 bytes). */
const WARM_UP_BYTES = 1024;

interface FrameIndex {
  readonly offsets: number[];
  /** Where the last frame ends (a trailing ID3v1 tag may follow). */
  readonly end: number;
  readonly samplesPerFrame: number;
  readonly sampleRateHz: number;
  readonly channelCount: 1 | 2;
}

/** Every frame of a clean stream (one stream, chained to the end), or null. */
function indexFrames(b: Uint8Array): FrameIndex | null {
  let i = id3v2Bytes(b);
  const first = mp3Header(b, i);
  if (!first) return null;
  const offsets: number[] = [];
  // The channel mode of the first frame: a stream that changes it is not cut.
  const mode = b[i + 3] >> 6;
  while (i < b.length) {
    const header = mp3Header(b, i);
    if (!header || header.key !== first.key || b[i + 3] >> 6 !== mode) break;
    if (i + header.lengthBytes > b.length) return null; // cut inside its last frame
    offsets.push(i);
    i += header.lengthBytes;
  }
  // Only an ID3v1 tag may follow the frames; anything else (junk, APE tags, a second stream) is not cut.
  const rest = b.length - i;
  const id3v1 = rest === 128 && b[i] === 0x54 && b[i + 1] === 0x41 && b[i + 2] === 0x47;
  if (rest !== 0 && !id3v1) return null;
  return { offsets, end: i, samplesPerFrame: first.samples, sampleRateHz: first.rateHz, channelCount: mode === 3 ? 1 : 2 };
}

/** The tag's audio frame count, encoder delay and padding, or null without a usable tag. */
function gaplessTag(b: Uint8Array, frameAt: number, index: FrameIndex): { frames: number; delay: number; padding: number } | null {
  const v1 = index.samplesPerFrame === 1152;
  const sideInfo = v1 ? (index.channelCount === 1 ? 17 : 32) : index.channelCount === 1 ? 9 : 17;
  let p = frameAt + 4 + sideInfo;
  const id = String.fromCharCode(b[p], b[p + 1], b[p + 2], b[p + 3]);
  if (id !== 'Xing' && id !== 'Info') return null;
  const view = new DataView(b.buffer, b.byteOffset, b.byteLength);
  const flags = view.getUint32(p + 4, false);
  p += 8;
  if (!(flags & 1)) return null;
  const frames = view.getUint32(p, false);
  p += 4;
  if (flags & 2) p += 4;
  if (flags & 4) p += 100;
  if (flags & 8) p += 4;
  const encoder = String.fromCharCode(b[p], b[p + 1], b[p + 2], b[p + 3]);
  if (encoder !== 'LAME' && encoder !== 'Lavc' && encoder !== 'Lavf') return null;
  if (p + 24 > index.offsets[1]) return null;
  const delay = (b[p + 21] << 4) | (b[p + 22] >> 4);
  const padding = ((b[p + 22] & 0x0f) << 8) | b[p + 23];
  return { frames, delay, padding };
}

/**
 * The parts of a clean gapless MP3 (`bytes`: the whole file), or null where the file must
 * be decoded whole (no tag, damage, junk, a tag that disagrees with the frames, too short).
 */
export function planMp3Parts(bytes: Uint8Array, options: Mp3PartOptions = {}): Mp3PartPlan | null {
  const { firstPartSeconds, partSeconds, minSeconds } = { ...DEFAULTS, ...options };
  const index = indexFrames(bytes);
  if (!index || index.offsets.length < 3) return null;
  const tag = gaplessTag(bytes, index.offsets[0], index);
  const audioFrames = index.offsets.length - 1; // the first frame holds the tag, no audio
  if (!tag || tag.frames !== audioFrames) return null;
  const spf = index.samplesPerFrame;
  const totalSamples = audioFrames * spf - tag.delay - tag.padding;
  // The trims FFmpeg makes must lie inside the first and the last frames' output.
  if (tag.delay + DECODER_DELAY >= audioFrames * spf || tag.padding < DECODER_DELAY || totalSamples <= 0) return null;
  if (totalSamples < minSeconds * index.sampleRateHz) return null;
  const framesOf = (seconds: number): number => Math.max(1, Math.round((seconds * index.sampleRateHz) / spf));
  // Warm-up: CHECK_FRAMES compared, after enough frames to hold the deepest bit reservoir.
  const shortestFrame = Math.min(...index.offsets.slice(2).map((o, k) => o - index.offsets[k + 1]));
  const warmUpFrames = CHECK_FRAMES + Math.max(2, Math.ceil(WARM_UP_BYTES / shortestFrame));
  // Cuts are frame indices (into offsets, the tag frame being 0) where a part ends.
  const cuts: number[] = [];
  let cut = 1 + framesOf(firstPartSeconds);
  while (cut + warmUpFrames < index.offsets.length) {
    cuts.push(cut);
    cut += framesOf(partSeconds);
  }
  // The last part holds at least the decoder's end trim (padding − 529 < 4096 samples) past its warm-up.
  const lastPartMinFrames = warmUpFrames + Math.ceil(4096 / spf) + 1;
  while (cuts.length > 0 && index.offsets.length - cuts[cuts.length - 1] < lastPartMinFrames) cuts.pop();
  if (cuts.length === 0) return null;
  const parts: Mp3Part[] = [];
  for (let k = 0; k <= cuts.length; k++) {
    const from = k === 0 ? 0 : cuts[k - 1] - warmUpFrames;
    const start = k === 0 ? 0 : index.offsets[from];
    const end = k === cuts.length ? bytes.length : index.offsets[cuts[k]];
    parts.push({ start, end, warmUpSamples: k === 0 ? 0 : warmUpFrames * spf, checkSamples: k === 0 ? 0 : CHECK_FRAMES * spf });
  }
  return { sampleRateHz: index.sampleRateHz, channelCount: index.channelCount, totalSamples, parts };
}
