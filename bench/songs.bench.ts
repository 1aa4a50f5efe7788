// Synthesizing and encoding a 3-minute song (the size of a typical upload), in × real time.
import { benchCase } from './harness.ts';
import { encodeFlac, encodeMp3, encodeOggVorbis, encodeWav, longSong, renderSong, type RenderedSong } from '../scripts/songs/index.ts';

const SONG_SECONDS = 180;
const threeMinutes = longSong(SONG_SECONDS);
const rendered = (): RenderedSong => renderSong(threeMinutes);

export const cases = [
  benchCase({
    name: 'synthesize + MP3-encode 3-min song',
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 3,
    warmup: 0, // each run compiles the encoder's WebAssembly anyway, as every real call does
    run: async () => {
      const song = renderSong(threeMinutes);
      return encodeMp3(song.channels, song.sampleRateHz);
    },
  }),
  benchCase({ name: 'synthesize 3-min song', unit: 'x-realtime', mediaSeconds: SONG_SECONDS, iterations: 5, run: rendered }),
  benchCase({
    name: 'WAV-encode 3-min song (PCM16)',
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 5,
    setup: rendered,
    run: (song: RenderedSong) => encodeWav(song.channels, song.sampleRateHz),
  }),
  benchCase({
    name: 'MP3-encode 3-min song (192 kb/s)',
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 3,
    warmup: 0,
    baseline: 'WAV-encode 3-min song (PCM16)',
    setup: rendered,
    run: (song: RenderedSong) => encodeMp3(song.channels, song.sampleRateHz),
  }),
  benchCase({
    name: 'Ogg-Vorbis-encode 3-min song (q5)',
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 3,
    warmup: 0,
    baseline: 'WAV-encode 3-min song (PCM16)',
    setup: rendered,
    run: (song: RenderedSong) => encodeOggVorbis(song.channels, song.sampleRateHz),
  }),
  benchCase({
    name: 'FLAC-encode 3-min song (16 bit)',
    unit: 'x-realtime',
    mediaSeconds: SONG_SECONDS,
    iterations: 3,
    baseline: 'WAV-encode 3-min song (PCM16)',
    setup: rendered,
    run: (song: RenderedSong) => encodeFlac(song.channels, song.sampleRateHz),
  }),
];
