// Judging a decode: is what came out the audio the file holds? A census of the container
// (stream-census.ts) says how many of its bytes are valid frames and how long they play;
// the decoder says how much it produced. Mostly invalid, or a decoded length far from
// what the frames hold, is refused; a little damage is analysed with a warning.
import { damagedError, type AudioAnalysisError } from './errors.ts';
import type { StreamCensus } from './stream-census.ts';

/** Below this share of valid bytes (or of the length the frames hold) a file is refused. */
export const MIN_INTACT_SHARE = 0.5;
/** Below this share the analysis goes ahead with a warning that some of it was skipped. */
export const WARN_INTACT_SHARE = 0.99;
/** Decoded audio may exceed what the frames hold by this factor plus a second (encoder padding, VBR tags). */
const MAX_EXCESS_FACTOR = 1.5;

export interface DecodeVerdict {
  /** Set when the file must be refused. */
  readonly error: AudioAnalysisError | null;
  readonly warnings: string[];
}

function percent(share: number): string {
  return `${Math.round(share * 100)}%`;
}

function censusCause(census: StreamCensus, more: string): Error {
  const holding = census.impliedSeconds?.toFixed(2) ?? '?';
  return new Error(`${census.format}: ${census.validBytes} of ${census.totalBytes} bytes in valid frames holding ${holding} s${more ? `; ${more}` : ''}`);
}

/** Before decoding: refuses a file most of whose bytes are not valid frames (pages). */
export function judgeStructure(name: string, census: StreamCensus | null, decoded = ''): AudioAnalysisError | null {
  if (!census || census.totalBytes === 0) return null;
  const validShare = census.validBytes / census.totalBytes;
  if (validShare >= MIN_INTACT_SHARE) return null;
  return damagedError(name, `only ${percent(validShare)} of it is valid ${census.format} data`, censusCause(census, decoded));
}

/**
 * `decodedSeconds`: what the decoder produced; `decoderMessages`: a summary of what it
 * complained about ('' when nothing), quoted in the refusal's cause and the warning.
 */
export function judgeDecode(name: string, census: StreamCensus | null, decodedSeconds: number, decoderMessages = ''): DecodeVerdict {
  const said = decoderMessages ? ` (${decoderMessages})` : '';
  if (!census || census.totalBytes === 0) {
    return { error: null, warnings: decoderMessages ? [`The decoder had trouble with "${name}"${said}; the audio it could read was analysed.`] : [] };
  }
  const validShare = census.validBytes / census.totalBytes;
  const implied = census.impliedSeconds;
  const decoded = `decoded ${decodedSeconds.toFixed(2)} s${decoderMessages ? `; decoder: ${decoderMessages}` : ''}`;
  const cause = censusCause(census, decoded);
  const structural = judgeStructure(name, census, decoded);
  if (structural) return { error: structural, warnings: [] };
  if (implied !== null && implied > 0) {
    if (decodedSeconds < MIN_INTACT_SHARE * implied) {
      return { error: damagedError(name, `${decodedSeconds.toFixed(1)} s of the ${implied.toFixed(1)} s its frames hold`, cause), warnings: [] };
    }
    if (decodedSeconds > MAX_EXCESS_FACTOR * implied + 1) {
      return { error: damagedError(name, `it decodes to ${decodedSeconds.toFixed(1)} s, but its frames hold ${implied.toFixed(1)} s`, cause), warnings: [] };
    }
  }
  // A file cut inside its last frame decodes one frame short: truncation, not damage.
  const decodedShare = implied !== null && implied > 0 ? Math.min(1, (decodedSeconds + census.lastFrameSeconds) / implied) : 1;
  const intact = Math.min(validShare, decodedShare);
  if (intact >= WARN_INTACT_SHARE && !decoderMessages) return { error: null, warnings: [] };
  const share = intact >= WARN_INTACT_SHARE ? 'a little' : `about ${percent(1 - intact)}`;
  return { error: null, warnings: [`"${name}" is partly damaged: ${share} of it could not be decoded and was skipped${said}; the rest was analysed.`] };
}

/**
 * WAV/FLAC headers state their length: decoding less is a truncated file (the part present
 * is analysed), unless the verdict already says it is damaged (which explains the loss).
 */
export function truncationWarnings(name: string, declaredSamples: number | null, decodedSamples: number, rateHz: number, verdict: DecodeVerdict): string[] {
  if (declaredSamples === null || decodedSamples >= 0.999 * declaredSamples || verdict.warnings.length > 0) return [];
  return [
    `"${name}" is truncated: its header promises ${(declaredSamples / rateHz).toFixed(1)} s but it holds ${(decodedSamples / rateHz).toFixed(1)} s; the part present was analysed.`,
  ];
}

/** Samples per block the burst gate judges at once. */
const BURST_BLOCK = 1024;
/** 12 dB over full scale: no valid lossy stream decodes to this; damaged ones do. */
const BURST_PEAK = 4;

/**
 * Decoders of damaged lossy streams can put out bursts far beyond full scale (|x| up to
 * 154 on an Ogg Vorbis file with 2 % of its bytes overwritten): one such burst swamps the
 * onset envelope, and the beat tracker then found 1 beat in 8 s of a 120 BPM song. Every
 * block of BURST_BLOCK samples whose peak (any channel, or not finite) exceeds BURST_PEAK
 * is silenced in all channels, in place; returns how many samples per channel were.
 * Only for lossy containers: a float WAV may hold loud audio as it is.
 */
export function silenceDecoderBursts(channels: readonly Float32Array[]): number {
  if (channels.length === 0) return 0;
  const length = Math.min(...channels.map((c) => c.length));
  let silenced = 0;
  for (let start = 0; start < length; start += BURST_BLOCK) {
    const end = Math.min(length, start + BURST_BLOCK);
    let burst = false;
    for (const c of channels) {
      for (let i = start; i < end && !burst; i++) if (!(Math.abs(c[i]) <= BURST_PEAK)) burst = true;
      if (burst) break;
    }
    if (!burst) continue;
    for (const c of channels) c.fill(0, start, end);
    silenced += end - start;
  }
  return silenced;
}

/** The warning for samples silenced by silenceDecoderBursts (none when there were none). */
export function burstWarnings(name: string, silencedSamples: number, rateHz: number): string[] {
  if (silencedSamples === 0) return [];
  const seconds = silencedSamples / rateHz;
  return [`"${name}" is partly damaged: ${seconds < 0.1 ? 'a moment' : `${seconds.toFixed(1)} s`} of it decoded to noise far louder than any audio and was silenced; the rest was analysed.`];
}

/**
 * silenceDecoderBursts for a signal that arrives in pieces (an MP3 decoded in parts): the
 * same blocks, counted from the signal's start, so the same samples are silenced. `push`
 * returns what is judged so far (whole blocks, in new arrays of its own), `flush` the rest.
 */
export class BurstGate {
  private carry: Float32Array<ArrayBuffer>[] = [];
  private silencedSamples = 0;

  get silenced(): number {
    return this.silencedSamples;
  }

  /** Samples per channel held back until the next piece completes their block. */
  get pending(): number {
    return this.carry[0]?.length ?? 0;
  }

  push(channels: readonly Float32Array[]): Float32Array<ArrayBuffer>[] {
    const carried = this.carry[0]?.length ?? 0;
    const length = carried + (channels[0]?.length ?? 0);
    const ready = length - (length % BURST_BLOCK);
    const joined = channels.map((c, i) => {
      const out = new Float32Array(length);
      if (carried > 0) out.set(this.carry[i]);
      out.set(c, carried);
      return out;
    });
    this.carry = joined.map((c) => c.slice(ready));
    const out = joined.map((c) => c.subarray(0, ready));
    this.silencedSamples += silenceDecoderBursts(out);
    return out;
  }

  flush(): Float32Array<ArrayBuffer>[] {
    const out = this.carry;
    this.carry = [];
    this.silencedSamples += silenceDecoderBursts(out);
    return out;
  }
}
