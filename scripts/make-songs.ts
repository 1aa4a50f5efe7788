// `npm run songs [-- --out <dir>] [--only <name>]`: synthesizes the project's songs and
// writes <name>.mp3 + <name>.beats.json for each, and songs.json (the list, and the demo).
import { mkdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import {
  beatsFileOf,
  DEMO_SONG_NAME,
  encodeMp3,
  MP3_BITRATE_KBPS,
  PROJECT_SONGS,
  renderSong,
  type SongIndexFile,
} from './songs/index.ts';

async function main(): Promise<void> {
  const { values } = parseArgs({
    options: { out: { type: 'string', default: 'public/songs' }, only: { type: 'string' } },
  });
  const outDir = values.out ?? 'public/songs';
  const chosen = values.only ? PROJECT_SONGS.filter((s) => s.name === values.only) : PROJECT_SONGS;
  if (chosen.length === 0) {
    throw new Error(`--only ${values.only}: no such song; choose one of ${PROJECT_SONGS.map((s) => s.name).join(', ')}`);
  }
  mkdirSync(outDir, { recursive: true });
  const index: SongIndexFile = { demo: DEMO_SONG_NAME, songs: [] };
  for (const description of chosen) {
    const started = performance.now();
    const song = renderSong(description);
    const mp3 = await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: MP3_BITRATE_KBPS });
    const audioFile = `${song.name}.mp3`;
    const beatsFile = `${song.name}.beats.json`;
    writeFileSync(path.join(outDir, audioFile), mp3);
    writeFileSync(path.join(outDir, beatsFile), `${JSON.stringify(beatsFileOf(song, audioFile), null, 2)}\n`);
    index.songs.push({ name: song.name, audioFile, beatsFile, durationSeconds: song.durationSeconds });
    const bpms = song.bpmSegments.map((s) => `${s.bpm} BPM ${s.beatsPerBar}/4 from ${s.startSeconds.toFixed(2)} s`).join(', ');
    console.log(
      `${audioFile}: ${song.durationSeconds} s, ${song.beatTimesSeconds.length} beats (${bpms}), ` +
        `${(mp3.length / 1024).toFixed(0)} KiB, ${(performance.now() - started).toFixed(0)} ms`,
    );
  }
  if (!values.only) writeFileSync(path.join(outDir, 'songs.json'), `${JSON.stringify(index, null, 2)}\n`);
}

main().catch((error: unknown) => {
  console.error(error instanceof Error ? error.message : error);
  process.exit(1);
});
