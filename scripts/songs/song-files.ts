// What `npm run songs` writes for each song: the audio and its beat ground truth.

import type { RenderedSong } from './render.ts';
import type { ResolvedTempoSegment } from './tempo-map.ts';

/** `<name>.beats.json`: times in seconds from the start of the decoded audio. */
export interface BeatsFile {
  name: string;
  audioFile: string;
  sampleRateHz: number;
  durationSeconds: number;
  bpmSegments: ResolvedTempoSegment[];
  beatTimesSeconds: number[];
  downbeatTimesSeconds: number[];
  generator: string;
}

/** `songs.json`: the list the app reads, and which song is the demo. */
export interface SongIndexFile {
  demo: string;
  songs: { name: string; audioFile: string; beatsFile: string; durationSeconds: number }[];
}

export const MP3_BITRATE_KBPS = 128;

export function beatsFileOf(song: RenderedSong, audioFile: string): BeatsFile {
  return {
    name: song.name,
    audioFile,
    sampleRateHz: song.sampleRateHz,
    durationSeconds: song.durationSeconds,
    bpmSegments: song.bpmSegments,
    beatTimesSeconds: Array.from(song.beatTimesSeconds),
    downbeatTimesSeconds: Array.from(song.downbeatTimesSeconds),
    generator: `npm run songs (scripts/make-songs.ts): synthesized, MP3 ${MP3_BITRATE_KBPS} kb/s CBR with a LAME gapless tag`,
  };
}

/** Narrows parsed JSON to a BeatsFile, naming the first field that is wrong. */
export function parseBeatsFile(json: unknown, source: string): BeatsFile {
  const fail = (field: string, expected: string): never => {
    throw new Error(`${source}: field "${field}" should be ${expected}`);
  };
  if (typeof json !== 'object' || json === null) return fail('(root)', 'an object');
  const o = json as Record<string, unknown>;
  const numbers = (field: string): number[] => {
    const v = o[field];
    if (!Array.isArray(v) || !v.every((x) => typeof x === 'number' && Number.isFinite(x))) return fail(field, 'an array of numbers');
    return v as number[];
  };
  const num = (field: string): number => (typeof o[field] === 'number' ? (o[field] as number) : fail(field, 'a number'));
  const str = (field: string): string => (typeof o[field] === 'string' ? (o[field] as string) : fail(field, 'a string'));
  const segments = o.bpmSegments;
  if (!Array.isArray(segments) || segments.length === 0) return fail('bpmSegments', 'a non-empty array');
  const bpmSegments = segments.map((s: unknown, i) => {
    if (typeof s !== 'object' || s === null) return fail(`bpmSegments[${i}]`, 'an object');
    const r = s as Record<string, unknown>;
    const keys = ['startBeat', 'startSeconds', 'bpm', 'beatsPerBar'] as const;
    for (const k of keys) if (typeof r[k] !== 'number') fail(`bpmSegments[${i}].${k}`, 'a number');
    return { startBeat: r.startBeat as number, startSeconds: r.startSeconds as number, bpm: r.bpm as number, beatsPerBar: r.beatsPerBar as number };
  });
  return {
    name: str('name'),
    audioFile: str('audioFile'),
    sampleRateHz: num('sampleRateHz'),
    durationSeconds: num('durationSeconds'),
    bpmSegments,
    beatTimesSeconds: numbers('beatTimesSeconds'),
    downbeatTimesSeconds: numbers('downbeatTimesSeconds'),
    generator: str('generator'),
  };
}
