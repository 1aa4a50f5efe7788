// Browser decoding: the browser's own decodeAudioData, in an OfflineAudioContext created
// at the file's own sample rate (read from the header), so the browser does not resample
// and our resampler in the worker does, as under Node. Only decoding runs on the UI
// thread (decodeAudioData itself works off-thread); everything else runs in the worker.
// A gapless MP3 is decoded in parts (mp3-parts.ts), so that the worker analyses the first
// ones while the rest decode: the same samples as the whole file's decode, bit for bit.
import { AUDIO_LIMITS, corruptError, emptyFileError, fileTooLargeError, notAudioError, sampleRateError, tooLongError } from './errors.ts';
import { BurstGate, burstWarnings, judgeDecode, judgeStructure, silenceDecoderBursts, truncationWarnings } from './decode-judge.ts';
import { planMp3Parts, type Mp3PartPlan } from './mp3-parts.ts';
import { declaredSampleCount, estimateDurationSeconds, isLossy, sniffContainer, sniffSampleRateHz, type AudioContainer } from './sniff.ts';
import { censusOf, type StreamCensus } from './stream-census.ts';

export interface DecodedChannels {
  /** One array per channel, at sampleRateHz. */
  channels: Float32Array[];
  sampleRateHz: number;
  warnings: string[];
}

/** Used when the header does not state the rate (m4a, webm): the browser resamples to it. */
const FALLBACK_RATE_HZ = 48000;

/** What the bytes say before any decoding; throws AudioAnalysisError for a file refused at once. */
export interface InspectedFile {
  readonly container: AudioContainer;
  readonly head: Uint8Array;
  readonly census: StreamCensus | null;
  readonly rateHz: number;
  /** An MP3 that can be decoded in parts (mp3-parts.ts); null: decode it whole. */
  readonly parts: Mp3PartPlan | null;
}

export function inspectForDecode(bytes: ArrayBuffer, name: string): InspectedFile {
  if (bytes.byteLength === 0) throw emptyFileError(name);
  if (bytes.byteLength > AUDIO_LIMITS.maxFileBytes) throw fileTooLargeError(name, bytes.byteLength);
  const head = new Uint8Array(bytes, 0, Math.min(bytes.byteLength, 4096));
  const container = sniffContainer(head);
  if (!container) throw notAudioError(name);
  const estimate = estimateDurationSeconds(head, bytes.byteLength);
  // 10% slack: VBR estimates from the first frame are approximate.
  if (estimate !== null && estimate > AUDIO_LIMITS.maxDurationSeconds * 1.1) throw tooLongError(estimate);
  const rateHz = sniffSampleRateHz(head) ?? FALLBACK_RATE_HZ;
  if (rateHz < AUDIO_LIMITS.minSampleRateHz || rateHz > AUDIO_LIMITS.maxSampleRateHz) throw sampleRateError(rateHz);
  // Most of it not valid frames: refused before the browser decodes noise out of it.
  const census = censusOf(container, new Uint8Array(bytes));
  const structural = judgeStructure(name, census);
  if (structural) throw structural;
  const intact = census !== null && census.validBytes === census.totalBytes;
  const parts = container === 'mp3' && intact ? planMp3Parts(new Uint8Array(bytes)) : null;
  return { container, head, census, rateHz, parts: parts && parts.sampleRateHz === rateHz ? parts : null };
}

export async function decodeInBrowser(bytes: ArrayBuffer, name: string, inspected: InspectedFile = inspectForDecode(bytes, name)): Promise<DecodedChannels> {
  const { container, head, census, rateHz } = inspected;
  const context = new OfflineAudioContext(1, 1, rateHz);
  let buffer: AudioBuffer;
  try {
    // decodeAudioData detaches its argument: give it a copy, the caller keeps the bytes.
    buffer = await context.decodeAudioData(bytes.slice(0));
  } catch (error) {
    throw corruptError(name, error);
  }
  if (buffer.length === 0) throw corruptError(name, new Error('no audio samples decoded'));
  // As under Node: far less (or more) audio than the valid frames hold is refused.
  const verdict = judgeDecode(name, census, buffer.duration);
  if (verdict.error) throw verdict.error;
  // Copies: the AudioBuffer keeps its own storage, ours is transferred to the worker.
  const channels = Array.from({ length: buffer.numberOfChannels }, (_, c) => buffer.getChannelData(c).slice());
  const silenced = isLossy(container) ? silenceDecoderBursts(channels) : 0;
  const warnings = [...verdict.warnings, ...truncationWarnings(name, declaredSampleCount(head), buffer.length, buffer.sampleRate, verdict), ...burstWarnings(name, silenced, buffer.sampleRate)];
  return { channels, sampleRateHz: buffer.sampleRate, warnings };
}

/**
 * Decodes an MP3 part after part (`inspected.parts`; the next part is asked of the browser's
 * decoder as soon as one is in): every piece of samples (bursts silenced as decodeInBrowser
 * does) goes to `sink` at its offset as soon as its part is decoded, `parts.totalSamples`
 * per channel in all. Returns the decode's warnings; or null where the parts did not join up
 * as the whole file's decode would (a part that failed, a warm-up that differs, a length
 * other than the tag's): then what the sink got must be dropped and the file decoded whole.
 * Throws AudioAnalysisError where the whole decode would refuse the file (judgeDecode).
 */
export async function decodePartsInBrowser(
  bytes: ArrayBuffer,
  name: string,
  inspected: InspectedFile,
  sink: (channels: Float32Array<ArrayBuffer>[], offset: number) => void,
  signal?: AbortSignal,
): Promise<string[] | null> {
  const plan = inspected.parts;
  if (!plan) return null;
  // One part at a time, the next asked for as soon as one is in: asked all at once, Chromium
  // decodes them side by side and takes both cores from the analysis the parts are for.
  const ask = (k: number): Promise<AudioBuffer> | null => {
    const part = plan.parts[k];
    if (!part) return null;
    const decode = new OfflineAudioContext(1, 1, plan.sampleRateHz).decodeAudioData(bytes.slice(part.start, part.end));
    // Nobody waits for one after a failure: keep it from being reported as unhandled.
    decode.catch(() => undefined);
    return decode;
  };
  let decoding = ask(0);
  const gate = new BurstGate();
  let written = 0;
  let previousTail: Float32Array[] = [];
  const deliver = (pieces: Float32Array<ArrayBuffer>[]): void => {
    const length = pieces[0].length;
    if (length === 0) return;
    // The sink may transfer the pieces (their length reads 0 afterwards).
    sink(pieces, written);
    written += length;
  };
  for (let k = 0; k < plan.parts.length; k++) {
    const part = plan.parts[k];
    let buffer: AudioBuffer;
    try {
      buffer = await decoding!;
    } catch {
      return null;
    }
    decoding = ask(k + 1);
    signal?.throwIfAborted();
    if (buffer.sampleRate !== plan.sampleRateHz || buffer.numberOfChannels !== plan.channelCount || buffer.length <= part.warmUpSamples) return null;
    const raw = Array.from({ length: buffer.numberOfChannels }, (_, c) => buffer.getChannelData(c));
    if (part.checkSamples > 0) {
      const from = part.warmUpSamples - part.checkSamples;
      for (let c = 0; c < raw.length; c++) {
        const tail = previousTail[c];
        for (let i = 0; i < part.checkSamples; i++) if (!Object.is(raw[c][from + i], tail[i])) return null;
      }
    }
    const last = k === plan.parts.length - 1;
    const produced = written + gate.pending;
    const end = last ? part.warmUpSamples + (plan.totalSamples - produced) : buffer.length;
    if (end > buffer.length || end < part.warmUpSamples) return null;
    const next = plan.parts[k + 1];
    if (next) previousTail = raw.map((c) => c.slice(buffer.length - next.checkSamples));
    deliver(gate.push(raw.map((c) => c.subarray(part.warmUpSamples, end))));
  }
  deliver(gate.flush());
  if (written !== plan.totalSamples) return null;
  const verdict = judgeDecode(name, inspected.census, plan.totalSamples / plan.sampleRateHz);
  if (verdict.error) throw verdict.error;
  return [...verdict.warnings, ...burstWarnings(name, gate.silenced, plan.sampleRateHz)];
}
