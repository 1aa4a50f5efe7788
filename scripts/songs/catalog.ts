// The project's own songs: the demo song and the beat ground truth for tests.
// Written to public/songs/ by `npm run songs`; any length can also be rendered in memory.

import type { SongDescription } from './render.ts';

/** The song the app plays when the user has none. */
export const DEMO_SONG_NAME = 'groove-120';

export const PROJECT_SONGS: readonly SongDescription[] = Object.freeze([
  {
    // 3/4 "oom-pah-pah": kick and bass on 1, chord stabs on 2 and 3; 45 beats, 15 bars.
    name: 'waltz-90',
    durationSeconds: 30.5,
    tempo: [{ startSeconds: 0.5, bpm: 90, beatsPerBar: 3 }],
    style: 'waltz',
    key: { tonicMidi: 62, mode: 'major' }, // D major
    progression: [1, 4, 5, 1, 6, 2, 5, 1],
    seed: 90,
  },
  {
    // 4/4 four-on-the-floor; 60 beats, 15 bars.
    name: 'groove-120',
    durationSeconds: 30.5,
    tempo: [{ startSeconds: 0.5, bpm: 120, beatsPerBar: 4 }],
    style: 'groove',
    key: { tonicMidi: 57, mode: 'minor' }, // A minor
    progression: [1, 6, 3, 7],
    seed: 120,
  },
  {
    // 24 beats at 96 BPM (15 s), then 132 BPM from 15.5 s to the end.
    name: 'tempo-jump',
    durationSeconds: 30.5,
    tempo: [
      { startSeconds: 0.5, bpm: 96, beatsPerBar: 4 },
      { startBeat: 24, bpm: 132, beatsPerBar: 4 },
    ],
    style: 'groove',
    key: { tonicMidi: 55, mode: 'major' }, // G major
    progression: [1, 5, 6, 4],
    seed: 96,
  },
]);

export function projectSong(name: string): SongDescription {
  const found = PROJECT_SONGS.find((s) => s.name === name);
  if (!found) {
    throw new Error(`no project song "${name}"; choose one of: ${PROJECT_SONGS.map((s) => s.name).join(', ')}`);
  }
  return found;
}

/** A groove song of any length (benchmarks: 3 minutes; stress tests: 60). */
export function longSong(
  durationSeconds: number,
  options: { sampleRateHz?: number; channelCount?: 1 | 2; bpm?: number; seed?: number } = {},
): SongDescription {
  return {
    name: `groove-${Math.round(durationSeconds)}s`,
    durationSeconds,
    sampleRateHz: options.sampleRateHz ?? 44100,
    channelCount: options.channelCount ?? 2,
    tempo: [{ startSeconds: 0.5, bpm: options.bpm ?? 120, beatsPerBar: 4 }],
    style: 'groove',
    key: { tonicMidi: 57, mode: 'minor' },
    progression: [1, 6, 3, 7, 1, 4, 5, 5],
    seed: options.seed ?? 7,
  };
}
