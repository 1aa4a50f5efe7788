// A song from bytes to its analysis, for the app page: the file's bytes (or the bundled
// demo song's, fetched from our own origin), decoded, its waveform peaks for the timeline,
// then analysed; each step reports progress, marks the journey (util/journey-marks.ts)
// and stops at once when the signal aborts.
import { markJourney } from '../util/journey-marks.ts';
import type { SongAnalysis, SongAnalyzer } from './services.ts';
import { TIMELINE_PEAK_BINS } from './timeline.ts';
import { computePeaks, mixToMono } from './waveform.ts';

export type SongSource = { readonly kind: 'file'; readonly file: File } | { readonly kind: 'demo' };

export interface SongPipelineHooks {
  progress(stage: 'decoding' | 'analysing', fraction: number): void;
  /** The song is decoded: its waveform can be drawn before the analysis is done. */
  decoded(buffer: AudioBuffer, peaks: Float32Array): void;
}

export async function decodeAndAnalyse(
  source: SongSource, name: string, analyzer: SongAnalyzer, demoSongUrl: string, signal: AbortSignal, hooks: SongPipelineHooks,
): Promise<{ buffer: AudioBuffer; analysis: SongAnalysis }> {
  hooks.progress('decoding', 0.05);
  const bytes = source.kind === 'demo' ? await fetchDemo(demoSongUrl, signal) : await source.file.arrayBuffer();
  signal.throwIfAborted();
  hooks.progress('decoding', 0.4);
  const buffer = await analyzer.decode(bytes, name, signal);
  signal.throwIfAborted();
  markJourney('song:decoded');
  hooks.progress('decoding', 1);
  const channels = Array.from({ length: buffer.numberOfChannels }, (_, c) => buffer.getChannelData(c));
  hooks.decoded(buffer, computePeaks(mixToMono(channels), TIMELINE_PEAK_BINS));
  const analysis = await analyzer.analyze(buffer, signal, (f) => hooks.progress('analysing', f));
  signal.throwIfAborted();
  markJourney('song:analysed');
  hooks.progress('analysing', 1);
  return { buffer, analysis };
}

async function fetchDemo(url: string, signal: AbortSignal): Promise<ArrayBuffer> {
  const response = await fetch(url, { signal });
  if (!response.ok) throw new Error(`The demo song could not be loaded (HTTP ${response.status}). Reload the page, or drop a song of your own.`);
  return response.arrayBuffer();
}
