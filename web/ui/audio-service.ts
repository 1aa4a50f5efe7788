// The page's song analyser over web/audio's client: the browser decodes, the analysis
// worker computes features, tempo and beats. An AudioBuffer copy is kept for playback.
import { AudioAnalyzerClient, type LiveAnalysisBatch, type LiveAnalysisHandle } from '../audio/client.ts';
import { decodeInBrowser } from '../audio/decode-browser.ts';
import type { SongAnalysis, SongAnalyzer } from './services.ts';

/** Seconds of silence analysed at start-up: loads the worker's code before any song. */
const WARM_UP_SECONDS = 2;
const WARM_UP_RATE_HZ = 22050;

export class WorkerSongAnalyzer implements SongAnalyzer {
  private readonly client = new AudioAnalyzerClient();
  /** Decoded channels per buffer (handed to the worker, which takes ownership). */
  private readonly decoded = new WeakMap<AudioBuffer, { channels: Float32Array[]; sampleRateHz: number; warnings: string[] }>();
  private warmUp: Promise<void> | null = null;

  prepare(): Promise<void> {
    this.warmUp ??= this.client
      .analyzeChannels([new Float32Array(WARM_UP_SECONDS * WARM_UP_RATE_HZ)], WARM_UP_RATE_HZ)
      .then(() => undefined);
    return this.warmUp;
  }

  async decode(bytes: ArrayBuffer, fileName: string, signal: AbortSignal): Promise<AudioBuffer> {
    const decoded = await decodeInBrowser(bytes, fileName);
    signal.throwIfAborted();
    const length = decoded.channels[0]?.length ?? 0;
    const buffer = new AudioBuffer({ length, numberOfChannels: decoded.channels.length, sampleRate: decoded.sampleRateHz });
    decoded.channels.forEach((channel, c) => buffer.getChannelData(c).set(channel));
    this.decoded.set(buffer, decoded);
    return buffer;
  }

  async analyze(buffer: AudioBuffer, signal: AbortSignal, onProgress: (fraction: number) => void): Promise<SongAnalysis> {
    await this.prepare();
    const decoded = this.decoded.get(buffer);
    this.decoded.delete(buffer);
    const channels = decoded?.channels ?? Array.from({ length: buffer.numberOfChannels }, (_, c) => buffer.getChannelData(c).slice());
    const result = await this.client.analyzeChannels(channels, buffer.sampleRate, {
      signal,
      onProgress: (progress) => onProgress(progress.fraction),
    }, decoded?.warnings ?? []);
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
