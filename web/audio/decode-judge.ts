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
