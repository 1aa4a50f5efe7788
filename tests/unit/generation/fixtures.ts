// Test fixtures for generation: the tiny model set (tiny_models.py) and synthetic songs.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { repoRoot } from '../../helpers/browser.ts';
import type { SongFeatures } from '../../../web/generation/engine.ts';

export const python = path.join(repoRoot, '.venv/bin/python');

export function requirePython(): string {
  if (!existsSync(python)) throw new Error(`${python} is missing: run "bash scripts/setup.sh python"`);
  return python;
}

/** Writes the tiny model set into a fresh temporary folder and returns it. */
export function makeTinyModels(extraArgs: string[] = []): string {
  const dir = mkdtempSync(path.join(tmpdir(), 'dance-tiny-models-'));
  execFileSync(requirePython(), [path.join(repoRoot, 'tests/unit/generation/tiny_models.py'), dir, ...extraArgs]);
  return dir;
}

/**
 * A synthetic song on the 10 fps grid: features that vary smoothly with time and a
 * steady beat (`bpm`, 0 = no beats). Deterministic from `frames`.
 */
export function syntheticSong(frames: number, bpm = 120, dims = 73): SongFeatures {
  const motion = new Float32Array(frames * dims);
  for (let f = 0; f < frames; f++) {
    for (let d = 0; d < dims; d++) motion[f * dims + d] = Math.sin(0.05 * f * (1 + (d % 7)) + d);
  }
  const beats: number[] = [];
  if (bpm > 0) for (let t = 0.25; t < frames / 10; t += 60 / bpm) beats.push(t);
  return { durationSeconds: frames / 10, beatTimesSeconds: beats, motion };
}

/** Writes features in the "Feature file" layout (motion rate only) for the Python reference. */
export function writeFeatureFolder(song: SongFeatures, dims = 73): string {
  const dir = mkdtempSync(path.join(tmpdir(), 'dance-features-'));
  mkdirSync(dir, { recursive: true });
  const frames = song.motion.length / dims;
  writeFileSync(path.join(dir, 'motion.f32'), Buffer.from(song.motion.buffer, song.motion.byteOffset, song.motion.byteLength));
  const layout = [
    { name: 'mfcc', offset: 0, size: 20 },
    { name: 'mfcc_delta', offset: 20, size: 20 },
    { name: 'mfcc_delta2', offset: 40, size: 20 },
    { name: 'chroma_cens', offset: 60, size: 12 },
    { name: 'onset_strength', offset: 72, size: 1 },
  ];
  writeFileSync(
    path.join(dir, 'features.json'),
    JSON.stringify({
      version: 1, sampleRateHz: 22050, hop: 512, frameSize: 2048, durationSeconds: song.durationSeconds, tempoBpm: 0,
      beatTimesSeconds: Array.from(song.beatTimesSeconds), analysisFrames: 0, motionFrames: frames, motionFps: 10,
      layout, files: { analysis: 'analysis.f32', motion: 'motion.f32' },
    }),
  );
  return dir;
}

/** The Python reference engine's dance (bench/reference_generate.py) of `song` with the models in `folder`. */
export function referencePositions(folder: string, song: SongFeatures, seed: number): Float32Array {
  const out = path.join(mkdtempSync(path.join(tmpdir(), 'dance-ref-')), 'positions.f32');
  execFileSync(requirePython(), [path.join(repoRoot, 'bench/reference_generate.py'), '--models', folder, '--features', writeFeatureFolder(song), '--out', out, '--seed', String(seed)]);
  const buf = readFileSync(out);
  return new Float32Array(buf.buffer, buf.byteOffset, buf.byteLength / 4);
}

/** Largest |a[i] − b[i]|. */
export function maxAbsDifference(a: ArrayLike<number>, b: ArrayLike<number>): number {
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
  return worst;
}
