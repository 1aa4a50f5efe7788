// The tempo warp (web/generation/tempo-warp.ts, spec.json `tempoWarp`): the warp itself,
// its Python twin (models/danceanyway/eval/tempo_warp.py, what the evaluation runs), and
// the engine with the shipped networks: a song at the reference tempo is danced bit for bit
// as without the warp, a faster one faster, and the Python reference engine
// (bench/reference_generate.py) gives the same warped dance.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { GenerationEngine, type SongFeatures } from '../../../web/generation/engine.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import {
  buildTempoWarp, DEFAULT_TEMPO_WARP, realFramesDone, realRangeOf, unwarpRows, warpBeatFrames, warpRows, type TempoWarpSpec,
} from '../../../web/generation/tempo-warp.ts';
import { beatFramesOf } from '../../../web/generation/window.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { maxAbsDifference, referencePositions, requirePython, syntheticSong } from './fixtures.ts';
import { jointSpeeds } from './motion-stats.ts';

const W: TempoWarpSpec = { ...DEFAULT_TEMPO_WARP, referenceBpm: 120 };
/** Beat frames every `period` frames from `first`. */
const steady = (first: number, period: number, count: number): Int32Array => Int32Array.from({ length: count }, (_, i) => first + Math.round(i * period));

describe('the warp', () => {
  test('a song at the reference tempo is not warped', () => {
    const warp = buildTempoWarp(steady(3, 5, 40), 220, 10, W);
    expect(warp.identity).toBe(true);
    expect(warp.warpedFrames).toBe(220);
    const rows = Float32Array.from({ length: 220 * 3 }, (_, i) => Math.sin(i));
    expect(Array.from(warpRows(rows, 3, warp))).toEqual(Array.from(rows));
  });

  test('1.25× the reference tempo runs the networks on 1.25× as many frames; beats move with τ', () => {
    const beats = steady(2, 4, 50); // 150 BPM at 10 fps
    const warp = buildTempoWarp(beats, 210, 10, W);
    for (const r of warp.beatRates) expect(r).toBeCloseTo(1.25, 12);
    expect(warp.warpedFrames).toBe(Math.ceil(209 * 1.25) + 1);
    const warped = warpBeatFrames(beats, warp);
    expect(Array.from(warped)).toEqual(Array.from(beats, (b) => Math.floor(1.25 * b + 0.5)));
  });

  test('a missed beat does not change the tempo around it; rates stay in [minRate, maxRate]', () => {
    const beats = Array.from(steady(0, 5, 30));
    beats.splice(15, 1); // one beat the tracker missed
    const warp = buildTempoWarp(Int32Array.from(beats), 160, 10, W);
    for (const r of warp.beatRates) expect(r).toBeCloseTo(1, 12);
    const fast = buildTempoWarp(steady(0, 2, 60), 130, 10, W); // 300 BPM
    const slow = buildTempoWarp(steady(0, 12, 10), 130, 10, W); // 50 BPM
    expect(Math.max(...fast.beatRates)).toBe(W.maxRate);
    expect(Math.min(...slow.beatRates)).toBe(W.minRate);
  });

  test('a tempo jump changes the rate within the span of beats around it', () => {
    const beats = [...Array.from(steady(0, 6, 25)), ...Array.from(steady(150, 4.5, 30))]; // 100 → 133 BPM at frame 150
    const warp = buildTempoWarp(Int32Array.from(beats), 290, 10, W);
    const rate = (f: number): number => warp.tau[f + 1] - warp.tau[f];
    expect(rate(100)).toBeCloseTo(100 / 120, 6);
    expect(rate(150 + 20)).toBeCloseTo(133.33 / 120, 2); // 2 s after the jump
    expect(rate(150 - 20)).toBeCloseTo(100 / 120, 6);
  });

  // Both read modes: the first version's (two feature rows interpolated, linear read-back)
  // and the default (the nearest feature row, Catmull-Rom read-back).
  const LINEAR: TempoWarpSpec = { ...W, features: 'linear', readBack: 'linear' };
  const modes: [string, TempoWarpSpec, number, number][] = [['linear', LINEAR, 0, 1], ['nearest + cubic', W, 1, 2]];

  test.each(modes)('reading back the warped rows gives the song\'s rows; the frame bookkeeping agrees (%s)', (_name, spec, behind, ahead) => {
    const T = 300;
    const beats = steady(1, 4, 70);
    const warp = buildTempoWarp(beats, T, 10, spec);
    const rows = Float32Array.from({ length: T * 2 }, (_, i) => Math.sin(0.02 * Math.floor(i / 2)) + (i % 2));
    const back = new Float32Array(T * 2);
    unwarpRows(warpRows(rows, 2, warp), back, 2, warp, 0, T);
    // (The last frame reads a warped frame past the song's end, which holds the last row;
    // the nearest row is up to half a warped frame off: 0.02 × 0.5 / 1.25 here.)
    const tolerance = spec.features === 'nearest' ? 1e-2 : 2e-4;
    for (let i = 0; i < (T - 1) * 2; i++) expect(Math.abs(back[i] - rows[i])).toBeLessThan(tolerance);
    expect(realFramesDone(warp, warp.warpedFrames)).toBe(T);
    const done = realFramesDone(warp, 100);
    expect(Math.floor(warp.tau[done - 1]) + ahead).toBeLessThan(100);
    expect(Math.floor(warp.tau[done]) + ahead).toBeGreaterThanOrEqual(100);
    const range = realRangeOf(warp, 100, 150);
    expect(Math.floor(warp.tau[range.startFrame]) + ahead).toBeGreaterThanOrEqual(100);
    expect(Math.floor(warp.tau[range.startFrame - 1]) + ahead).toBeLessThan(100);
    expect(Math.floor(warp.tau[range.startFrame + range.frameCount - 1]) - behind).toBeLessThan(150);
    expect(Math.floor(warp.tau[range.startFrame + range.frameCount]) - behind).toBeGreaterThanOrEqual(150);
  });

  test('the nearest feature row keeps an onset\'s height; the cubic read-back keeps the motion\'s speed', () => {
    const T = 200;
    const warp = (spec: TempoWarpSpec) => buildTempoWarp(steady(1, 5, 40), T, 10, spec); // 120 BPM at 110: r 1.09
    const onset = new Float32Array(T);
    for (let t = 10; t < T; t += 7) onset[t] = 1;
    const peaks = (spec: TempoWarpSpec): number => {
      const w = warpRows(onset, 1, warp(spec));
      return w.reduce((a, v) => a + (v > 0.99 ? 1 : 0), 0) / w.reduce((a, v) => a + (v > 1e-6 ? 1 : 0), 0);
    };
    const slow = { ...W, referenceBpm: 110 };
    expect(peaks({ ...slow, features: 'nearest' })).toBe(1); // every onset row is read whole
    expect(peaks({ ...slow, features: 'linear' })).toBeLessThan(0.5); // most are split between two warped frames
    // A zigzag motion (a joint that reverses every warped frame) read back: linear cuts each
    // corner, Catmull-Rom follows the curve through the frames.
    const wp = warp({ ...slow, readBack: 'cubic' });
    const zig = Float32Array.from({ length: wp.warpedFrames }, (_, j) => Math.sin(j * 1.3));
    const speed = (spec: TempoWarpSpec): number => {
      const back = new Float32Array(T);
      unwarpRows(zig, back, 1, warp(spec), 0, T);
      let s = 0;
      for (let n = 1; n < T; n++) s += Math.abs(back[n] - back[n - 1]);
      return s;
    };
    expect(speed({ ...slow, readBack: 'cubic' })).toBeGreaterThan(1.05 * speed({ ...slow, readBack: 'linear' }));
  });

  test.each(modes)('the Python twin computes the same warp (%s)', (_name, spec) => {
    const beats = [...Array.from(steady(3, 6, 20)), ...Array.from(steady(130, 3.7, 40)), 290, 293];
    const T = 300;
    const rows = Float32Array.from({ length: T * 3 }, (_, i) => Math.cos(0.07 * i));
    const dir = mkdtempSync(path.join(tmpdir(), 'dance-warp-'));
    writeFileSync(path.join(dir, 'in.json'), JSON.stringify({ beats, T, spec, rows: Array.from(rows) }));
    const script = [
      'import json, sys, numpy as np',
      `sys.path.insert(0, ${JSON.stringify(path.join(repoRoot, 'models'))})`,
      'from danceanyway.eval import tempo_warp as TW',
      `d = json.load(open(${JSON.stringify(path.join(dir, 'in.json'))}))`,
      'w = TW.TempoWarpSpec.from_spec({"tempoWarp": d["spec"]})',
      'warp = TW.build(np.array(d["beats"]), d["T"], 10.0, w)',
      'rows = np.array(d["rows"], np.float32).reshape(d["T"], 3)',
      'warped = TW.warp_rows(rows, warp)',
      'print(json.dumps({"tau": warp.tau.tolist(), "frames": warp.warped_frames, "beats": TW.warp_beat_frames(np.array(d["beats"]), warp).tolist(),',
      '  "warped": warped.reshape(-1).tolist(), "back": TW.unwarp_rows(warped, warp).reshape(-1).tolist()}))',
    ].join('\n');
    const py = JSON.parse(execFileSync(requirePython(), ['-c', script], { encoding: 'utf8' })) as { tau: number[]; frames: number; beats: number[]; warped: number[]; back: number[] };
    const warp = buildTempoWarp(Int32Array.from(beats), T, 10, spec);
    expect(py.frames).toBe(warp.warpedFrames);
    for (let n = 0; n < T; n++) expect(Math.abs(py.tau[n] - warp.tau[n])).toBeLessThan(1e-9);
    expect(py.beats).toEqual(Array.from(warpBeatFrames(Int32Array.from(beats), warp)));
    const warped = warpRows(rows, 3, warp);
    const back = new Float32Array(T * 3);
    unwarpRows(warped, back, 3, warp, 0, T);
    for (let i = 0; i < warped.length; i++) expect(Math.abs(py.warped[i] - warped[i])).toBeLessThan(1e-6);
    for (let i = 0; i < back.length; i++) expect(Math.abs(py.back[i] - back[i])).toBeLessThan(1e-6);
  });
});

describe('the engine with tempoWarp (the shipped networks)', () => {
  const shipped = path.join(repoRoot, 'public/models');
  let folder = '';
  let plain: GenerationEngine;
  let warped: GenerationEngine;

  beforeAll(async () => {
    folder = mkdtempSync(path.join(tmpdir(), 'dance-tempo-warp-'));
    for (const file of ['bps.onnx', 'rps.onnx', 'traj.onnx', 'seeds.json']) symlinkSync(path.join(shipped, file), path.join(folder, file));
    const spec = JSON.parse(readFileSync(path.join(shipped, 'spec.json'), 'utf8')) as Record<string, unknown>;
    const plainFolder = mkdtempSync(path.join(tmpdir(), 'dance-no-warp-'));
    for (const file of ['bps.onnx', 'rps.onnx', 'traj.onnx', 'seeds.json']) symlinkSync(path.join(shipped, file), path.join(plainFolder, file));
    const { tempoWarp: _shipped, ...rest } = spec;
    writeFileSync(path.join(folder, 'spec.json'), JSON.stringify({ ...rest, tempoWarp: W }));
    writeFileSync(path.join(plainFolder, 'spec.json'), JSON.stringify(rest));
    [plain, warped] = await Promise.all([
      loadModelSet(folderModelSource(plainFolder)).then((m) => GenerationEngine.create(m)),
      loadModelSet(folderModelSource(folder)).then((m) => GenerationEngine.create(m)),
    ]);
  }, 120_000);
  afterAll(async () => {
    await Promise.all([plain?.dispose(), warped?.dispose()]);
  });

  /** A song whose beats are `bpm` apart on the 10 fps grid (its features as syntheticSong's). */
  const songAt = (bpm: number, frames: number): SongFeatures => syntheticSong(frames, bpm);

  test('at the reference tempo the dance is the unwarped engine\'s, bit for bit', async () => {
    const song = songAt(120, 260);
    const warp = buildTempoWarp(beatFramesOf(song.beatTimesSeconds, 10, 260), 260, 10, W);
    expect(warp.identity).toBe(true);
    const [a, b] = await Promise.all([plain.generate(song, { seed: 3 }), warped.generate(song, { seed: 3 })]);
    expect(Array.from(b.positions)).toEqual(Array.from(a.positions));
  });

  test('at 1.5× the reference tempo the dance moves faster than the unwarped engine\'s', async () => {
    // The fast song's warped features are the slow song's features read at 1.5× the rate,
    // so its dance moves at about 1.5× the speed of the unwarped engine's on the same features.
    const fast = songAt(180, 300);
    const [a, b] = await Promise.all([plain.generate(fast, { seed: 5 }), warped.generate(fast, { seed: 5 })]);
    expect(b.frameCount).toBe(300);
    expect(b.complete).toBe(true);
    const J = a.skeleton.jointNames.length;
    const speed = (m: typeof a): number => jointSpeeds(m.positions, m.frameCount, J).reduce((x, y) => x + y, 0);
    const ratio = speed(b) / speed(a);
    console.log(`joint speed, warped / unwarped engine at 180 BPM (rate 1.5): ${ratio.toFixed(2)}`);
    expect(ratio).toBeGreaterThan(1.1);
    for (const v of b.positions) expect(Number.isFinite(v)).toBe(true);
  });

  test('the Python reference engine gives the same warped dance within 1e-3', async () => {
    const song = songAt(150, 240);
    const motion = await warped.generate(song, { seed: 4 });
    const reference = referencePositions(folder, song, 4);
    expect(reference.length).toBe(motion.positions.length);
    const worst = maxAbsDifference(reference, motion.positions);
    console.log(`warped engine vs Python reference, max |Δ| = ${worst.toExponential(2)} m`);
    expect(worst).toBeLessThan(1e-3);
  });
});
