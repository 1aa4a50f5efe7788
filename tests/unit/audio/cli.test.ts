// The command lines, run as the dataset build runs them (tsx, separate process).
import { execFile } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { promisify } from 'node:util';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { FEATURE_DIM, FEATURE_LAYOUT } from '../../../web/audio/constants.ts';
import { encodeWav, projectSong, renderSong } from '../../../scripts/songs/index.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { beatFMeasure } from './beat-metrics.ts';

const run = promisify(execFile);
const tsx = path.join(repoRoot, 'node_modules/.bin/tsx');
let dir = '';
let wav = '';
let truth: Float64Array;

beforeAll(() => {
  dir = mkdtempSync(path.join(tmpdir(), 'audio-cli-'));
  const song = renderSong({ ...projectSong('waltz-90'), durationSeconds: 12.34 });
  truth = song.beatTimesSeconds;
  wav = path.join(dir, 'waltz.wav');
  writeFileSync(wav, encodeWav(song.channels, song.sampleRateHz));
  writeFileSync(path.join(dir, 'bad.mp3'), 'not audio');
}, 60_000);
afterAll(() => rmSync(dir, { recursive: true, force: true }));

function readMatrix(file: string): Float32Array {
  const bytes = readFileSync(file);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  return Float32Array.from({ length: bytes.byteLength / 4 }, (_, i) => view.getFloat32(i * 4, true));
}

describe('npm run analyze', () => {
  it('prints duration, tempo and beat count; --json gives duration, tempo and beats', async () => {
    const text = await run(tsx, ['web/cli/analyze.ts', wav], { cwd: repoRoot });
    expect(text.stdout).toMatch(/duration 12\.34 s\ntempo {4}(89|90)\.\d BPM\nbeats {4}\d+/);
    const json = JSON.parse((await run(tsx, ['web/cli/analyze.ts', wav, '--json'], { cwd: repoRoot })).stdout) as { duration: number; tempo: number; beats: number[] };
    expect(json.duration).toBeCloseTo(12.34, 6);
    expect(Math.abs(json.tempo - 90)).toBeLessThan(1.8);
    expect(beatFMeasure(json.beats, truth)).toBeGreaterThanOrEqual(0.95);
  });

  it('fails with the message and status 1 on a bad file, status 2 on bad usage', async () => {
    const bad = await run(tsx, ['web/cli/analyze.ts', path.join(dir, 'bad.mp3')], { cwd: repoRoot }).catch((e: { code: number; stderr: string }) => e);
    expect(bad).toMatchObject({ code: 1, stderr: expect.stringMatching(/^error: "bad\.mp3" is not an audio file/) });
    const usage = await run(tsx, ['web/cli/analyze.ts'], { cwd: repoRoot }).catch((e: { code: number; stderr: string }) => e);
    expect(usage).toMatchObject({ code: 2, stderr: expect.stringMatching(/usage: npm run analyze/) });
  });
});

describe('npm run features', () => {
  it('writes features.json + analysis.f32 + motion.f32 as ARCHITECTURE.md specifies, also in --batch', async () => {
    const list = path.join(dir, 'list.tsv');
    writeFileSync(list, `${wav}\t${path.join(dir, 'a')}\n${path.join(dir, 'bad.mp3')}\t${path.join(dir, 'b')}\n${wav}\t${path.join(dir, 'c')}\n`);
    const batch = await run(tsx, ['web/cli/features.ts', '--batch', list], { cwd: repoRoot }).catch((e: { code: number; stderr: string }) => e);
    expect(batch).toMatchObject({ code: 1, stderr: expect.stringMatching(/bad\.mp3.*not an audio file[\s\S]*2\/3 songs done/) });
    expect(existsSync(path.join(dir, 'b', 'features.json'))).toBe(false);
    await run(tsx, ['web/cli/features.ts', wav, '--out', path.join(dir, 'single')], { cwd: repoRoot });
    for (const out of ['a', 'c', 'single']) {
      const meta = JSON.parse(readFileSync(path.join(dir, out, 'features.json'), 'utf8'));
      expect(meta).toMatchObject({ version: 1, sampleRateHz: 22050, hop: 512, frameSize: 2048, motionFps: 10, files: { analysis: 'analysis.f32', motion: 'motion.f32' } });
      expect(meta.durationSeconds).toBeCloseTo(12.34, 6);
      expect(meta.analysisFrames).toBe(1 + Math.floor((12.34 * 22050) / 512));
      expect(meta.motionFrames).toBe(124);
      expect(meta.layout).toEqual(FEATURE_LAYOUT.map((b) => ({ ...b })));
      expect(beatFMeasure(meta.beatTimesSeconds, truth)).toBeGreaterThanOrEqual(0.95);
      expect(meta.beatFrames.map((f: number) => (f * 512) / 22050)).toEqual(meta.beatTimesSeconds);
      const analysis = readMatrix(path.join(dir, out, 'analysis.f32'));
      const motion = readMatrix(path.join(dir, out, 'motion.f32'));
      expect(analysis.length).toBe(meta.analysisFrames * FEATURE_DIM);
      expect(motion.length).toBe(meta.motionFrames * FEATURE_DIM);
      // Motion frame 5 = mean of the analysis frames centred in [0.5, 0.6) s (22..25), MFCC c1.
      const members = [22, 23, 24, 25];
      expect((members.map((i) => (i * 512) / 22050)).every((t) => t >= 0.5 && t < 0.6)).toBe(true);
      const mean = members.reduce((s, i) => s + analysis[i * FEATURE_DIM + 1], 0) / members.length;
      expect(motion[5 * FEATURE_DIM + 1]).toBeCloseTo(mean, 3);
    }
    expect(readFileSync(path.join(dir, 'a', 'analysis.f32'))).toEqual(readFileSync(path.join(dir, 'single', 'analysis.f32')));
  });
});
