// Browser decoding: the browser's own decodeAudioData, in an OfflineAudioContext created
// at the file's own sample rate (read from the header), so the browser does not resample
// and our resampler in the worker does, as under Node. Only decoding runs on the UI
// thread (decodeAudioData itself works off-thread); everything else runs in the worker.
import { AUDIO_LIMITS, corruptError, emptyFileError, fileTooLargeError, notAudioError, sampleRateError, tooLongError } from './errors.ts';
import { burstWarnings, judgeDecode, judgeStructure, silenceDecoderBursts, truncationWarnings } from './decode-judge.ts';
import { declaredSampleCount, estimateDurationSeconds, isLossy, sniffContainer, sniffSampleRateHz } from './sniff.ts';
import { censusOf } from './stream-census.ts';

export interface DecodedChannels {
  /** One array per channel, at sampleRateHz. */
  channels: Float32Array[];
  sampleRateHz: number;
  warnings: string[];
}

/** Used when the header does not state the rate (m4a, webm): the browser resamples to it. */
const FALLBACK_RATE_HZ = 48000;

export async function decodeInBrowser(bytes: ArrayBuffer, name: string): Promise<DecodedChannels> {
  if (bytes.byteLength === 0) throw emptyFileError(name);
  if (bytes.byteLength > AUDIO_LIMITS.maxFileBytes) throw fileTooLargeError(name, bytes.byteLength);
  const head = new Uint8Array(bytes, 0, Math.min(bytes.byteLength, 4096));
  const container = sniffContainer(head);
  if (!container) throw notAudioError(name);
  const estimate = estimateDurationSeconds(head, bytes.byteLength);
  // 10% slack: VBR estimates from the first frame are approximate.
  if (estimate !== null && estimate > AUDIO_LIMITS.maxDurationSeconds * 1.1) throw tooLongError(estimate);
  const rate = sniffSampleRateHz(head) ?? FALLBACK_RATE_HZ;
  if (rate < AUDIO_LIMITS.minSampleRateHz || rate > AUDIO_LIMITS.maxSampleRateHz) throw sampleRateError(rate);
  // Most of it not valid frames: refused before the browser decodes noise out of it.
  const census = censusOf(container, new Uint8Array(bytes));
  const structural = judgeStructure(name, census);
  if (structural) throw structural;
  const context = new OfflineAudioContext(1, 1, rate);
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
