// One widget's "song → dance": fetch the song, decode and analyse it (shared analysis
// worker), then generate the dance on the shared model runtime. Each stage reports
// progress; everything stops when `signal` aborts. No DOM here besides Web Audio.
import { editsFromUrl } from '../generation/edits.ts';
import type { DanceMotion } from '../motion/types.ts';
import type { SongAnalysis } from '../ui/services.ts';
import { fetchBytes } from './fetch-bytes.ts';
import type { RuntimeLease } from './runtime.ts';

export const WIDGET_STAGES = Object.freeze(['models', 'fetching', 'decoding', 'analysing', 'generating'] as const);
export type WidgetStage = (typeof WIDGET_STAGES)[number];

/** What the widget says while each stage runs. */
export const STAGE_TEXT: Readonly<Record<WidgetStage, string>> = Object.freeze({
  models: 'Loading the dance models…',
  fetching: 'Loading the song…',
  decoding: 'Decoding the song…',
  analysing: 'Listening for the beat…',
  generating: 'Choreographing…',
});
export const NO_SONG_TEXT = 'Set the src attribute to a song (MP3, WAV, Ogg, FLAC…).';
export const LISTEN_TEXT = 'Press Listen to dance to the music in the room.';

export type ProgressListener = (stage: WidgetStage, fraction: number) => void;

export interface LoadedSong {
  readonly src: string;
  readonly buffer: AudioBuffer;
  readonly analysis: SongAnalysis;
}

export interface StartedDance {
  readonly seed: number;
  /** The edits attribute the dance was made with (link form), or null. */
  readonly edits: string | null;
  /** Playable (at least one window), still growing until `finished` settles. */
  readonly motion: DanceMotion;
  readonly finished: Promise<void>;
}

/** The file name a URL ends in (for messages and the decoder's format hints). */
function fileNameOf(url: string): string {
  const last = new URL(url).pathname.split('/').pop() ?? '';
  return decodeURIComponent(last) || url;
}

export async function loadSong(lease: RuntimeLease, src: string, signal: AbortSignal, onProgress: ProgressListener): Promise<LoadedSong> {
  onProgress('fetching', 0);
  const bytes = await fetchBytes(src, 'song', 'src', signal, (f) => onProgress('fetching', f));
  signal.throwIfAborted();
  onProgress('decoding', 0);
  const buffer = await lease.analyzer.decode(bytes, fileNameOf(src), signal);
  signal.throwIfAborted();
  onProgress('decoding', 1);
  onProgress('analysing', 0);
  const analysis = await lease.analyzer.analyze(buffer, signal, (f) => onProgress('analysing', f));
  signal.throwIfAborted();
  onProgress('analysing', 1);
  return { src, buffer, analysis };
}

/** Waits for the shared models, then starts generating; resolves at the first window. */
export async function startDance(lease: RuntimeLease, song: LoadedSong, seed: number, edits: string | null, signal: AbortSignal, onProgress: ProgressListener): Promise<StartedDance> {
  onProgress('models', 0);
  try {
    await lease.prepared;
  } catch (error) {
    const detail = error instanceof Error ? error.message : String(error);
    throw new Error(`The dance models could not be loaded (${detail}). Check the models attribute: it must point at the folder with spec.json, seeds.json and the .onnx files.`);
  }
  signal.throwIfAborted();
  onProgress('models', 1);
  onProgress('generating', 0);
  const { motion, finished, editing } = await lease.generator.start(song.analysis, seed, signal, (p) =>
    onProgress('generating', p.windowCount > 0 ? p.windowsDone / p.windowCount : 0),
  { edits: edits === null ? undefined : editsFromUrl(edits) ?? undefined });
  signal.throwIfAborted();
  // Edits that do not fit this song are dropped; say so rather than show another dance silently.
  if (editing.editsError) console.warn(`<dance-anyway>: ${editing.editsError}`);
  return { seed, edits, motion, finished };
}
