// Bad input: every case ends in a typed AudioAnalysisError with a user-facing message, or
// in documented behaviour (truncated files are analysed as far as they decode, with a
// warning where the header says how long they should be; silence has no tempo and no
// beats; songs under 7 s are analysed with a warning). Never a hang.
import { mkdtempSync, rmSync, writeFileSync, openSync, ftruncateSync, closeSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { analyzeFile } from '../../../web/audio/analyze-file.ts';
import { analyzeSamples } from '../../../web/audio/analyze.ts';
import { decodeFileToMono } from '../../../web/audio/decode-node.ts';
import { AudioAnalysisError, type AudioErrorCode } from '../../../web/audio/errors.ts';
import { encodeFlac, encodeMp3, encodeOggVorbis, encodeWav, projectSong, renderSong } from '../../../scripts/songs/index.ts';

let dir = '';
const fixtures: Record<string, Uint8Array> = {};

function garble(bytes: Uint8Array, keep: number): Uint8Array {
  const out = bytes.slice();
  let seed = 1;
  for (let i = keep; i < out.length; i++) {
    seed = (seed * 1103515245 + 12345) >>> 0;
    out[i] = seed >>> 24;
  }
  return out;
}

function write(name: string, bytes: Uint8Array): string {
  const file = path.join(dir, name);
  writeFileSync(file, bytes);
  return file;
}

async function expectError(promise: Promise<unknown>, code: AudioErrorCode, message: RegExp): Promise<AudioAnalysisError> {
  const error = await promise.then(
    () => null,
    (e: unknown) => e,
  );
  expect(error).toBeInstanceOf(AudioAnalysisError);
  const typed = error as AudioAnalysisError;
  expect(typed.code).toBe(code);
  expect(typed.userMessage).toMatch(message);
  return typed;
}

beforeAll(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'audio-bad-input-'));
  const song = renderSong({ ...projectSong('groove-120'), durationSeconds: 10 });
  fixtures.wav = encodeWav(song.channels, song.sampleRateHz);
  fixtures.mp3 = await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 128 });
  fixtures.ogg = await encodeOggVorbis(song.channels, song.sampleRateHz);
  fixtures.flac = encodeFlac(song.channels, song.sampleRateHz);
}, 120_000);

afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('files that are not (whole) audio', () => {
  it('rejects a text file, an empty file and a directory', async () => {
    await expectError(analyzeFile(write('notes.mp3', new TextEncoder().encode('not audio\n'.repeat(100)))), 'not-audio', /is not an audio file.*mp3, ogg \(Vorbis\), wav or flac/);
    await expectError(analyzeFile(write('empty.wav', new Uint8Array(0))), 'empty-file', /is empty \(0 bytes\)/);
    const sub = path.join(dir, 'folder.mp3');
    mkdirSync(sub);
    await expectError(analyzeFile(sub), 'not-audio', /is not a file/);
  });

  it.each(['wav', 'mp3', 'ogg', 'flac'])('rejects a %s cut inside its header', async (format) => {
    const cut = { wav: 30, mp3: 300, ogg: 100, flac: 60 }[format] ?? 0;
    await expectError(analyzeFile(write(`head.${format}`, fixtures[format].slice(0, cut))), 'corrupt', /could not be decoded \(truncated or damaged\)/);
  });

  it.each(['mp3', 'ogg', 'flac'])('rejects a %s whose body is garbage', async (format) => {
    await expectError(analyzeFile(write(`garbage.${format}`, garble(fixtures[format], 200))), 'corrupt', /could not be decoded/);
  });

  it.each(['wav', 'flac'])('analyses a %s cut in half as far as it goes, and says it is truncated', async (format) => {
    const result = await analyzeFile(write(`half.${format}`, fixtures[format].slice(0, fixtures[format].length >> 1)));
    expect(result.durationSeconds).toBeGreaterThan(4.5);
    expect(result.durationSeconds).toBeLessThan(5.5);
    expect(result.warnings.join(' ')).toMatch(/is truncated: its header promises 10\.0 s/);
  });

  it.each(['mp3', 'ogg'])('analyses a %s cut in half as far as it goes (no length in its header)', async (format) => {
    const result = await analyzeFile(write(`half.${format}`, fixtures[format].slice(0, fixtures[format].length >> 1)));
    expect(result.durationSeconds).toBeGreaterThan(4.5);
    expect(result.beatTimesSeconds.length).toBeGreaterThan(5);
  });

  it('refuses files over the size cap before reading them', async () => {
    const file = path.join(dir, 'huge.wav');
    const fd = openSync(file, 'w');
    ftruncateSync(fd, 600 * 1024 * 1024); // sparse: no disk used
    closeSync(fd);
    await expectError(analyzeFile(file), 'file-too-large', /files up to 512 MB are accepted/);
  });
});

describe('durations', () => {
  it('silence: no tempo (0) and no beats, with a warning', async () => {
    const result = await analyzeFile(write('silence.wav', encodeWav([new Float32Array(44100 * 8)], 44100)));
    expect(result.tempoBpm).toBe(0);
    expect(result.beatTimesSeconds.length).toBe(0);
    expect(result.warnings.join(' ')).toMatch(/silent/);
    expect(result.motionFrames).toBe(80);
  });

  it('under 1 s is refused; 1–7 s is analysed with a warning', async () => {
    const song = renderSong({ ...projectSong('groove-120'), durationSeconds: 5 });
    await expectError(analyzeSamples(song.channels.map((c) => c.subarray(0, 20000)), 44100), 'too-short', /0\.5 s long; at least 1 s is needed/);
    const result = await analyzeSamples(song.channels, 44100);
    expect(result.warnings.join(' ')).toMatch(/shorter than one 7 s dance window/);
    expect(result.beatTimesSeconds.length).toBeGreaterThan(4);
  });

  it('over 30 minutes is refused: in memory at once, from a file while streaming (memory stays bounded)', async () => {
    await expectError(analyzeSamples(new Float32Array(8000 * 31 * 60), 8000), 'too-long', /31 min 0 s long; songs up to 30 minutes/);
    // 31 minutes of 22050 Hz mono: decoding stops at the 30-minute mark instead of holding it all.
    const samples = new Float32Array(22050 * 31 * 60);
    for (let i = 0; i < samples.length; i += 11025) samples[i] = 0.5;
    const file = write('long.wav', encodeWav([samples], 22050));
    await expectError(decodeFileToMono(file), 'too-long', /longer than 30 minutes/);
  }, 60_000);
});

describe('sample rates and channels', () => {
  it('refuses rates outside 8–192 kHz and channel counts outside 1–8', async () => {
    const x = new Float32Array(48000 * 2);
    await expectError(analyzeSamples(x, 4000), 'sample-rate', /4000 Hz; rates from 8000 to 192000 Hz/);
    await expectError(analyzeSamples(x, 384000), 'sample-rate', /384000 Hz/);
    await expectError(analyzeSamples([], 44100), 'channels', /0 channels; 1 to 8/);
    await expectError(analyzeSamples(Array.from({ length: 9 }, () => x), 44100), 'channels', /9 channels/);
  });

  it('decodes a 6-channel 192 kHz WAV and a mono 8 kHz FLAC', async () => {
    const song = renderSong({ ...projectSong('groove-120'), durationSeconds: 8, sampleRateHz: 192000, channelCount: 2 });
    const six = [0, 1, 2, 3, 4, 5].map((c) => song.channels[c % 2]);
    const wide = await analyzeFile(write('six.wav', encodeWav(six, 192000)));
    expect(wide.durationSeconds).toBeCloseTo(8, 3);
    expect(Math.abs(wide.tempoBpm - 120)).toBeLessThan(2.4);
    const low = renderSong({ ...projectSong('groove-120'), durationSeconds: 8, sampleRateHz: 8000, channelCount: 1 });
    const narrow = await analyzeFile(write('low.flac', encodeFlac(low.channels, 8000)));
    expect(Math.abs(narrow.tempoBpm - 120)).toBeLessThan(2.4);
  });

  it('refuses samples that are not numbers, and stops when aborted', async () => {
    const x = new Float32Array(44100 * 2);
    x[1000] = Number.NaN;
    await expectError(analyzeSamples(x, 44100), 'corrupt', /could not be decoded/);
    const controller = new AbortController();
    controller.abort();
    await expectError(analyzeSamples(new Float32Array(44100 * 2), 44100, { signal: controller.signal }), 'aborted', /cancelled/);
  });
});
