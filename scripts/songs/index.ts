// The project's song synthesizer and audio file writers (Node; tests, benchmarks, `npm run songs`).
export { beatGrid, resolveTempoMap, type BeatGrid, type ResolvedTempoSegment, type TempoSegment } from './tempo-map.ts';
export { composeScore, triad, DRUM_INSTRUMENTS, type Instrument, type Key, type Note, type SongStyle } from './score.ts';
export { renderSong, type RenderedSong, type RenderOptions, type SongDescription, type StemName } from './render.ts';
export { DEMO_SONG_NAME, PROJECT_SONGS, projectSong, longSong } from './catalog.ts';
export { encodeWav, decodeWav, type WavFormat, type WavOptions, type DecodedWav } from './wav.ts';
export { encodeMp3, encodeOggVorbis, MP3_SAMPLE_RATES_HZ, type Mp3Options, type OggVorbisOptions } from './lossy.ts';
export { encodeFlac, type FlacOptions } from './flac.ts';
export { beatsFileOf, parseBeatsFile, MP3_BITRATE_KBPS, type BeatsFile, type SongIndexFile } from './song-files.ts';
