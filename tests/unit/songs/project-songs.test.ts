// The committed songs in public/songs/ are what the generator makes now, and decode to it.
import decode from 'audio-decode';
import { readFileSync, statSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, test } from 'vitest';
import { beatsFileOf, parseBeatsFile, PROJECT_SONGS, renderSong, type SongIndexFile } from '../../../scripts/songs/index.ts';
import { bestLag, snrDb } from './signal.ts';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../..');

const songsDir = path.join(repoRoot, 'public/songs');
const STALE = 'public/songs/ is out of date with scripts/songs/: run `npm run songs` and commit the result';

describe('public/songs', () => {
  test('songs.json lists every project song and names an existing demo; all files together stay small', () => {
    const index = JSON.parse(readFileSync(path.join(songsDir, 'songs.json'), 'utf8')) as SongIndexFile;
    expect(index.songs.map((s) => s.name)).toEqual(PROJECT_SONGS.map((s) => s.name));
    expect(index.songs.map((s) => s.name)).toContain(index.demo);
    const totalBytes = index.songs.reduce(
      (n, s) => n + statSync(path.join(songsDir, s.audioFile)).size + statSync(path.join(songsDir, s.beatsFile)).size,
      0,
    );
    expect(totalBytes).toBeLessThan(3 * 1024 * 1024);
  });

  test.each(PROJECT_SONGS.map((s) => s.name))('%s: beats file and MP3 match a fresh render', async (name) => {
    const description = PROJECT_SONGS.find((s) => s.name === name)!;
    const song = renderSong(description);
    const beats = parseBeatsFile(JSON.parse(readFileSync(path.join(songsDir, `${name}.beats.json`), 'utf8')), `${name}.beats.json`);
    expect(beats, STALE).toEqual(beatsFileOf(song, `${name}.mp3`));
    expect(beats.beatTimesSeconds.length).toBeGreaterThan(40);
    const decoded = await decode(new Uint8Array(readFileSync(path.join(songsDir, `${name}.mp3`))));
    expect(decoded.sampleRate).toBe(44100);
    expect(decoded.channelData).toHaveLength(2);
    for (let c = 0; c < 2; c++) {
      expect(decoded.channelData[c].length).toBe(Math.round(beats.durationSeconds * beats.sampleRateHz));
      expect(bestLag(song.channels[c], decoded.channelData[c], 600), STALE).toBe(0);
      expect(snrDb(song.channels[c], decoded.channelData[c]), STALE).toBeGreaterThan(12);
    }
  });
});
