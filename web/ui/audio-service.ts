// The page's song analyser over web/audio's client: the browser decodes, the analysis
// worker computes features, tempo and beats. An AudioBuffer copy is kept for playback.
import { AudioAnalyzerClient, type AnalysisPayload, type LiveAnalysisBatch, type LiveAnalysisHandle } from '../audio/client.ts';
import { decodeInBrowser, inspectForDecode } from '../audio/decode-browser.ts';
import type { SongAnalysis, SongAnalyzer } from './services.ts';

/**
 * Seconds analysed at start-up: loads the workers' code before any song, and runs it (a
 * click a beat at 120 BPM, at 48 kHz, as most songs are): the resampler and the feature
 * worker, which a song at 22 050 Hz (or silence) would leave out, meet the first song warm.
 */
const WARM_UP_SECONDS = 2;
const WARM_UP_RATE_HZ = 48000;

function warmUpSignal(): Float32Array {
  const samples = new Float32Array(WARM_UP_SECONDS * WARM_UP_RATE_HZ);
  for (let beat = 0; beat * 0.5 < WARM_UP_SECONDS; beat++) {
    const at = beat * 0.5 * WARM_UP_RATE_HZ;
    for (let i = 0; i < 480 && at + i < samples.length; i++) samples[at + i] = 0.5 * Math.sin(i * 0.3) * (1 - i / 480);
  }
  return samples;
}

/** A streamed analysis' progress: the last fraction, and whom to tell once analyze() is called. */
interface StreamProgress {
  onProgress: ((fraction: number) => void) | null;
  last: number;
}

export class WorkerSongAnalyzer implements SongAnalyzer {
  private readonly client = new AudioAnalyzerClient();
  /** Decoded channels per buffer (handed to the worker, which takes ownership). */
  private readonly decoded = new WeakMap<AudioBuffer, { channels: Float32Array[]; sampleRateHz: number; warnings: string[] }>();
  /** Songs analysed while they decoded (MP3s in parts): the analysis under way, and its progress so far. */
  private readonly streamed = new WeakMap<AudioBuffer, { analysis: Promise<AnalysisPayload>; progress: StreamProgress }>();
  private warmUp: Promise<void> | null = null;

  prepare(): Promise<void> {
    this.warmUp ??= this.client
      .analyzeChannels([warmUpSignal()], WARM_UP_RATE_HZ)
      .then(() => undefined);
    return this.warmUp;
  }

  async decode(bytes: ArrayBuffer, fileName: string, signal: AbortSignal): Promise<AudioBuffer> {
    const inspected = inspectForDecode(bytes, fileName);
    const plan = inspected.parts;
    if (plan) {
      // An MP3 in parts: the worker analyses each as it is decoded, and it is copied into the playback buffer.
      const buffer = new AudioBuffer({ length: plan.totalSamples, numberOfChannels: plan.channelCount, sampleRate: plan.sampleRateHz });
      const progress: StreamProgress = { onProgress: null, last: 0 };
      const streamed = await this.client.analyzeWhileDecoding(bytes, fileName, inspected, (channels, offset) => {
        channels.forEach((channel, c) => buffer.copyToChannel(channel, c, offset));
      }, {
        signal,
        onProgress: (p) => {
          progress.last = p.fraction;
          progress.onProgress?.(p.fraction);
        },
      });
      signal.throwIfAborted();
      if (streamed) {
        this.streamed.set(buffer, { analysis: streamed.analysis, progress });
        return buffer;
      }
    }
    const decoded = await decodeInBrowser(bytes, fileName, inspected);
    signal.throwIfAborted();
    const length = decoded.channels[0]?.length ?? 0;
    const buffer = new AudioBuffer({ length, numberOfChannels: decoded.channels.length, sampleRate: decoded.sampleRateHz });
    decoded.channels.forEach((channel, c) => buffer.getChannelData(c).set(channel));
    this.decoded.set(buffer, decoded);
    return buffer;
  }

  async analyze(buffer: AudioBuffer, signal: AbortSignal, onProgress: (fraction: number) => void): Promise<SongAnalysis> {
    const streamed = this.streamed.get(buffer);
    this.streamed.delete(buffer);
    let result: AnalysisPayload;
    if (streamed) {
      // Under way since decoding began (decode's signal cancels it).
      onProgress(streamed.progress.last);
      streamed.progress.onProgress = onProgress;
      result = await streamed.analysis;
    } else {
      await this.prepare();
      const decoded = this.decoded.get(buffer);
      this.decoded.delete(buffer);
      const channels = decoded?.channels ?? Array.from({ length: buffer.numberOfChannels }, (_, c) => buffer.getChannelData(c).slice());
      result = await this.client.analyzeChannels(channels, buffer.sampleRate, {
        signal,
        onProgress: (progress) => onProgress(progress.fraction),
      }, decoded?.warnings ?? []);
    }
    return {
      durationSeconds: result.durationSeconds,
      tempoBpm: result.tempoBpm,
      beatTimesSeconds: Float32Array.from(result.beatTimesSeconds),
      features: { durationSeconds: result.durationSeconds, beatTimesSeconds: result.beatTimesSeconds, motion: result.motion },
      warnings: result.warnings,
    };
  }

  /** A live analysis in the same worker (live mode). */
  openLive(sampleRateHz: number, onBatch: (batch: LiveAnalysisBatch) => void, onError: (userMessage: string) => void, samples: MessagePort): LiveAnalysisHandle {
    return this.client.openLive(sampleRateHz, onBatch, onError, samples);
  }

  dispose(): void {
    this.client.dispose();
  }
}
