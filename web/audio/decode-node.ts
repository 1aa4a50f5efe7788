// Node-side decoding: audio-decode (the wasm-audio-decoders family: mpg123 for mp3,
// libvorbis, libFLAC; plain parsing for wav) streamed chunk by chunk, each chunk
// downmixed and pushed through our resampler, so memory holds only the 22050 Hz mono
// signal and decoding stops as soon as a file runs past 30 minutes.
import { createReadStream } from 'node:fs';
import { open, stat } from 'node:fs/promises';
import path from 'node:path';
import { decodeChunked } from 'audio-decode';
import { ANALYSIS_SAMPLE_RATE_HZ } from './constants.ts';
import {
  AUDIO_LIMITS,
  AudioAnalysisError,
  channelsError,
  corruptError,
  emptyFileError,
  fileTooLargeError,
  notAudioError,
  sampleRateError,
  tooLongError,
} from './errors.ts';
import { burstWarnings, judgeDecode, silenceDecoderBursts, truncationWarnings } from './decode-judge.ts';
import { withDecoderMessages } from './decoder-messages.ts';
import { StreamingResampler, downmixToMono } from './resample.ts';
import { StreamCensusBuilder } from './stream-census.ts';
import { declaredSampleCount, estimateDurationSeconds, isLossy, sniffContainer, type AudioContainer } from './sniff.ts';

export interface DecodedMono {
  /** (N,) mono at 22050 Hz. */
  samples: Float32Array;
  /** The file's own rate and channel count. */
  sourceSampleRateHz: number;
  sourceChannels: number;
  /** Source samples per channel / source rate. */
  durationSeconds: number;
  /** Documented conditions (a truncated file analysed as far as it goes). */
  warnings: string[];
}

/** Lossy codecs stay below ~1 Mbit/s; a file decoding to far less audio than its size is damaged. */
const MAX_LOSSY_BYTES_PER_SECOND = 125_000;

/** Growable Float32 buffer. */
class SampleSink {
  private data = new Float32Array(1 << 20);
  length = 0;
  append(chunk: Float32Array): void {
    if (this.length + chunk.length > this.data.length) {
      const grown = new Float32Array(Math.max(this.length + chunk.length, this.data.length * 2));
      grown.set(this.data.subarray(0, this.length));
      this.data = grown;
    }
    this.data.set(chunk, this.length);
    this.length += chunk.length;
  }
  result(): Float32Array {
    return this.data.slice(0, this.length);
  }
}

/** Decodes an audio file to mono 22050 Hz. Throws AudioAnalysisError with a user-facing message. */
export async function decodeFileToMono(filePath: string, onProgress?: (fraction: number) => void): Promise<DecodedMono> {
  const name = path.basename(filePath);
  const info = await stat(filePath);
  if (!info.isFile()) throw new AudioAnalysisError('not-audio', `"${filePath}" is not a file. Give the path of an audio file.`);
  if (info.size === 0) throw emptyFileError(name);
  if (info.size > AUDIO_LIMITS.maxFileBytes) throw fileTooLargeError(name, info.size);
  const head = new Uint8Array(Math.min(info.size, 4096));
  const handle = await open(filePath, 'r');
  try {
    await handle.read(head, 0, head.length, 0);
  } finally {
    await handle.close();
  }
  const container = sniffContainer(head);
  if (!container) throw notAudioError(name);
  // As in the browser: a header that states a length past the limit is refused before
  // decoding 30 minutes of it (10% slack: lossy estimates come from the first frame).
  const estimate = estimateDurationSeconds(head, info.size);
  if (estimate !== null && estimate > AUDIO_LIMITS.maxDurationSeconds * 1.1) throw tooLongError(estimate);

  return withDecoderMessages(async (messages) => {
    const { mono, census } = await decodeStream(filePath, name, container, info.size, onProgress);
    const verdict = judgeDecode(name, census.finish(), mono.durationSeconds, messages.summary());
    if (verdict.error) throw verdict.error;
    const rate = mono.sourceSampleRateHz;
    mono.warnings.push(...verdict.warnings, ...truncationWarnings(name, declaredSampleCount(head), Math.round(mono.durationSeconds * rate), rate, verdict));
    return mono;
  });
}

async function decodeStream(
  filePath: string,
  name: string,
  container: AudioContainer,
  fileBytes: number,
  onProgress?: (fraction: number) => void,
): Promise<{ mono: DecodedMono; census: StreamCensusBuilder }> {
  const stream = createReadStream(filePath, { highWaterMark: 1 << 18 });
  const census = new StreamCensusBuilder(container);
  // The census reads every chunk on its way to the decoder.
  const counted = (async function* () {
    for await (const chunk of stream as AsyncIterable<Uint8Array>) {
      census.push(chunk);
      yield chunk;
    }
  })();
  const sink = new SampleSink();
  const maxOutput = AUDIO_LIMITS.maxDurationSeconds * ANALYSIS_SAMPLE_RATE_HZ;
  let resampler: StreamingResampler | null = null;
  let sourceRate = 0;
  let sourceChannels = 0;
  let sourceSamples = 0;
  let silenced = 0;
  const lossy = isLossy(container);
  try {
    for await (const chunk of decodeChunked(counted, container)) {
      const channels = chunk.channelData;
      if (channels.length === 0 || channels[0].length === 0) continue;
      if (!resampler) {
        sourceRate = chunk.sampleRate;
        sourceChannels = channels.length;
        if (!(sourceRate >= AUDIO_LIMITS.minSampleRateHz && sourceRate <= AUDIO_LIMITS.maxSampleRateHz && Number.isInteger(sourceRate))) {
          throw sampleRateError(sourceRate);
        }
        if (sourceChannels > AUDIO_LIMITS.maxChannels) throw channelsError(sourceChannels);
        resampler = new StreamingResampler(sourceRate, ANALYSIS_SAMPLE_RATE_HZ);
      }
      sourceSamples += channels[0].length;
      if (lossy) silenced += silenceDecoderBursts(channels);
      onProgress?.(stream.bytesRead / fileBytes);
      sink.append(sourceRate === ANALYSIS_SAMPLE_RATE_HZ ? downmixToMono(channels).slice() : resampler.push(downmixToMono(channels)));
      if (sink.length > maxOutput) throw tooLongError(null);
    }
  } catch (error) {
    stream.destroy();
    if (error instanceof AudioAnalysisError) throw error;
    throw corruptError(name, error);
  }
  if (!resampler || sourceSamples === 0) throw corruptError(name, new Error('no audio samples decoded'));
  const durationSeconds = sourceSamples / sourceRate;
  if (isLossy(container) && fileBytes / durationSeconds > MAX_LOSSY_BYTES_PER_SECOND) {
    throw corruptError(name, new Error(`only ${durationSeconds.toFixed(2)} s decoded from ${fileBytes} bytes`));
  }
  if (sourceRate !== ANALYSIS_SAMPLE_RATE_HZ) sink.append(resampler.flush());
  return { mono: { samples: sink.result(), sourceSampleRateHz: sourceRate, sourceChannels, durationSeconds, warnings: burstWarnings(name, silenced, sourceRate) }, census };
}
