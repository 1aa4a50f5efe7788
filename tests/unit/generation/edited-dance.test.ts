// Beat edits through the real engine and the shipped networks (Node, onnxruntime WASM):
// only the edited window and the next change, bit for bit nothing else; the joins stay
// as smooth as the dance's own window joins; edits applied one by one, undone, or given
// all at once (a link, the CLI) give the same dance.
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { execFile } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { promisify } from 'node:util';
import { analyzeFile } from '../../../web/audio/analyze-file.ts';
import type { AudioAnalysis } from '../../../web/audio/analyze.ts';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import type { DanceEditing as EditableDance } from '../../../web/generation/warped-dance.ts';
import { alternativeDrawSeeds, ownerWindow, quantizePose, withEdit, writeEditsFile, type BeatEdit, type DanceEdits } from '../../../web/generation/edits.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { silenceFeatures } from '../../../web/generation/silence.ts';
import { JOIN_EASE_FRAMES } from '../../../web/motion/grounding.ts';
import type { DanceMotion } from '../../../web/motion/types.ts';
import type { DanceJson } from '../../../web/motion/export-json.ts';
import type { ModelSession } from '../../../web/generation/onnx.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { jointSpeeds } from './motion-stats.ts';
import { buildTempoWarp, warpBeatFrames, type TempoWarp } from '../../../web/generation/tempo-warp.ts';
import { beatFramesOf } from '../../../web/generation/window.ts';

const SEED = 3;
/** The join test's bound (shipped-motion.test.ts): per-phase mean joint speed max/median. */
const MAX_PHASE_RATIO = 2.5;
const songFile = path.join(repoRoot, 'public/songs/groove-120.mp3');

let engine: GenerationEngine;
let song: AudioAnalysis;
let silence: Float32Array;
let joints: number;
/** The shipped spec's tempo warp of the song: its windows are on the warped grid (null: none). */
let warp: TempoWarp | null = null;
const warpedBeat = new Map<number, number>();

/** The first real frame that reads warped frame w or later (w itself without a warp). */
function real(w: number): number {
  if (!warp) return w;
  let n = 0;
  while (n < warp.realFrames && warp.tau[n] < w) n++;
  return n;
}

/** The window (of the grid the engine runs on) whose BPS token holds a beat. */
function windowOf(beatFrame: number): number {
  return ownerWindow(warpedBeat.get(beatFrame) ?? beatFrame, engine.spec);
}

beforeAll(async () => {
  const models = await loadModelSet(folderModelSource(path.join(repoRoot, 'public/models')));
  engine = await GenerationEngine.create(models);
  joints = models.spec.joints.length;
  silence = await silenceFeatures();
  song = await analyzeFile(songFile);
  const frames = song.motion.length / 73;
  const beats = beatFramesOf(song.beatTimesSeconds, 10, frames);
  if (models.spec.tempoWarp) {
    const w = buildTempoWarp(beats, frames, 10, models.spec.tempoWarp);
    const moved = warpBeatFrames(beats, w);
    if (!w.identity && moved.length === beats.length) {
      warp = w;
      beats.forEach((b, i) => warpedBeat.set(b, moved[i]));
    }
  }
}, 400_000);
afterAll(async () => {
  await engine?.dispose();
});

async function openDance(edits: DanceEdits = []): Promise<{ dance: EditableDance; motion: DanceMotion }> {
  const motion = engine.createMotion(song);
  const dance = engine.openDance(song, motion, { seed: SEED, silenceFeatures: silence });
  for await (const _window of dance.generate(edits)) {
    // frames land in `motion`
  }
  return { dance, motion };
}

/** Frames where `a` and `b` differ at all. */
function changedFrames(a: Float32Array, b: Float32Array): number[] {
  const J3 = joints * 3;
  const out: number[] = [];
  for (let f = 0; f < a.length / J3; f++) {
    for (let i = f * J3; i < (f + 1) * J3; i++) {
      if (a[i] !== b[i]) {
        out.push(f);
        break;
      }
    }
  }
  return out;
}


const median = (values: ArrayLike<number>): number => {
  const sorted = Array.from(values).sort((a, b) => a - b);
  return sorted[sorted.length >> 1];
};

/** Mean angle (radians) between the bone vectors of two poses (bones × 3). */
function meanBoneAngle(a: Float32Array, b: Float32Array): number {
  let sum = 0;
  for (let i = 0; i < a.length; i += 3) sum += Math.acos(Math.min(1, a[i] * b[i] + a[i + 1] * b[i + 1] + a[i + 2] * b[i + 2]));
  return sum / (a.length / 3);
}

describe('beat edits on the shipped models', () => {
  let base: { dance: EditableDance; motion: DanceMotion };
  let baseline: Float32Array;
  beforeAll(async () => {
    base = await openDance();
    baseline = base.motion.positions.slice();
  }, 120_000);

  test('an edit changes only its window and the next; the beat takes the chosen pose; undo gives the exact old dance back', async () => {
    const { dance, motion } = base;
    const g = engine.spec;
    const beat = [...dance.editableBeatFrames].find((f) => ownerWindow(f, g) === 2)!;
    // The most different of the four draws the app offers.
    const seeds = alternativeDrawSeeds(SEED, beat, 4);
    const four = await dance.alternatives(beat, seeds);
    const far = four.draws.map((d) => meanBoneAngle(four.current, d));
    const drawSeed = seeds[far.indexOf(Math.max(...far))];
    const offered = await dance.alternatives(beat, [drawSeed]);
    expect(meanBoneAngle(offered.current, offered.draws[0])).toBeGreaterThan(0.04);
    const ranges = await dance.setEdits([{ window: 2, beatFrame: beat, choice: { drawSeed }, locked: false }]);
    // Window k keeps frames 50k + 20 … 50k + 69, window k + 1 (re-seeded) the next 50 (with
    // the tempo warp, of the warped grid: the real frames reading them, one either side).
    const k = windowOf(beat);
    const [from, to] = warp ? [real(k * 50 + 20) - 1, real((k + 1) * 50 + 70) + 1] : [k * 50 + 20, (k + 1) * 50 + 70];
    if (warp) {
      expect(ranges.length).toBe(1);
      expect(ranges[0].startFrame).toBeGreaterThanOrEqual(from);
      expect(ranges[0].startFrame + ranges[0].frameCount).toBeLessThanOrEqual(to);
    } else {
      expect(ranges).toEqual([{ startFrame: from, frameCount: 50 }, { startFrame: from + 50, frameCount: 50 }]);
    }
    const changed = changedFrames(baseline, motion.positions);
    expect(changed.length).toBeGreaterThan(20);
    expect(Math.min(...changed)).toBeGreaterThanOrEqual(from);
    expect(Math.max(...changed)).toBeLessThan(to);
    for (const f of changed) expect(ranges.some((r) => f >= r.startFrame && f < r.startFrame + r.frameCount)).toBe(true);
    // The dance now passes through the offered pose at the beat (RPS in-fills around it and
    // the engine pins the beat: window.ts pinKeyPoses).
    const now = await dance.alternatives(beat, []);
    expect(meanBoneAngle(now.current, offered.draws[0])).toBeLessThan(0.01);
    // Undo: the previous (empty) edit list gives back the dance bit for bit.
    await dance.setEdits([]);
    expect(changedFrames(baseline, motion.positions)).toEqual([]);
  }, 120_000);

  test('edits one at a time, as a link or the CLI gives them all at once, make the same dance', async () => {
    const { dance, motion } = base;
    const g = engine.spec;
    const picks = [...dance.editableBeatFrames].filter((_, i) => i % 9 === 4);
    let edits: DanceEdits = [];
    for (const [i, f] of picks.entries()) {
      const w = ownerWindow(f, g);
      edits = withEdit(edits, { window: w, beatFrame: f, choice: i % 2 ? 'mirror' : { drawSeed: alternativeDrawSeeds(SEED, f, 2)[1] }, locked: i === 0 });
      await dance.setEdits(edits);
    }
    const fresh = await openDance(edits);
    expect(changedFrames(fresh.motion.positions, motion.positions)).toEqual([]);
    expect(fresh.motion.frameCount).toBe(motion.frameCount);
    // Dropping the last edit is the same as never having made it.
    const fewer = edits.slice(0, -1);
    await dance.setEdits(fewer);
    expect(changedFrames((await openDance(fewer)).motion.positions, motion.positions)).toEqual([]);
    await dance.setEdits([]);
  }, 300_000);

  test('edit edges are as smooth as window joins: the join test holds on a dance edited in every window', async () => {
    const { dance, motion } = base;
    const g = engine.spec;
    const edits: BeatEdit[] = [];
    for (let w = 0; w < dance.windowCount; w += 2) {
      const f = [...dance.editableBeatFrames].find((b) => ownerWindow(b, g) === w);
      if (f !== undefined) edits.push({ window: w, beatFrame: f, choice: w % 4 ? 'mirror' : { drawSeed: alternativeDrawSeeds(SEED, f, 1)[0] }, locked: false });
    }
    await dance.setEdits(edits);
    const speeds = jointSpeeds(motion.positions, motion.frameCount, joints);
    const baseSpeeds = jointSpeeds(baseline, motion.frameCount, joints);
    const hop = g.hopFrames;
    const sums = new Float64Array(hop);
    const counts = new Float64Array(hop);
    for (let t = hop; t < motion.frameCount; t++) {
      sums[t % hop] += speeds[t];
      counts[t % hop] += 1;
    }
    const profile = Array.from(sums, (s, p) => s / counts[p]);
    expect(Math.max(...profile) / median(profile), profile.map((v) => v.toFixed(3)).join(' ')).toBeLessThan(MAX_PHASE_RATIO);
    // At each edge (the edited window's first frame, the first frame held to the old
    // dance, one either side) the speed is no more than the dance's own there, +25 %.
    let edge = 0;
    let old = 0;
    for (const e of edits) {
      const k = windowOf(e.beatFrame);
      const from = k === 0 ? 1 : real(k * hop + g.seedFrames);
      const held = real((k + 1) * hop + g.windowFrames - g.seedFrames);
      for (const t of [from - 1, from, from + 1, held - 1, held, held + 1]) {
        if (t < 1 || t >= motion.frameCount) continue;
        edge += speeds[t];
        old += baseSpeeds[t];
      }
    }
    expect(edge / old).toBeLessThan(1.25);
    expect(median(speeds)).toBeGreaterThan(0.005); // still dancing
    // The floor test's join bound (floor.test.ts): the root steps at an edit's edges no
    // further than its largest step anywhere else, and the feet are on the floor there.
    const root = engine.spec.parents.indexOf(-1);
    const J3 = joints * 3;
    const step = (f: number): number => {
      const a = (f - 1) * J3 + root * 3;
      const b = f * J3 + root * 3;
      return Math.hypot(motion.positions[b] - motion.positions[a], motion.positions[b + 1] - motion.positions[a + 1], motion.positions[b + 2] - motion.positions[a + 2]);
    };
    const edgesWarped = edits.flatMap((e) => [windowOf(e.beatFrame) * hop + g.seedFrames, (windowOf(e.beatFrame) + 1) * hop + g.windowFrames - g.seedFrames]);
    const edges = new Set(edgesWarped.map(real).filter((f) => f > 0 && f < motion.frameCount));
    const elsewhere = Array.from({ length: motion.frameCount - 1 }, (_, i) => i + 1).filter((f) => !edges.has(f)).map(step);
    const atEdges = [...edges].map(step);
    console.log(`edited in every other window: phase ratio ${(Math.max(...profile) / median(profile)).toFixed(2)} (bound ${MAX_PHASE_RATIO}); ` +
      `joint speed at the edges ${(edge / old).toFixed(3)}× the unedited dance's (bound 1.25); root step at edges max ${Math.max(...atEdges).toFixed(4)} m, elsewhere max ${Math.max(...elsewhere).toFixed(4)} m`);
    expect(Math.max(...atEdges)).toBeLessThanOrEqual(Math.max(...elsewhere));
    const feet = ['left_heel', 'left_toe', 'right_heel', 'right_toe'].map((n) => engine.spec.joints.indexOf(n));
    for (const w of edgesWarped) {
      const f = real(w + JOIN_EASE_FRAMES);
      if (f + 1 < motion.frameCount) expect(Math.min(...feet.map((j) => motion.positions[f * J3 + j * 3 + 1]))).toBeCloseTo(0, 6);
    }
    await dance.setEdits([]);
  }, 300_000);

  test('a literal pose (a locked edit carried to another seed) is held at its beat', async () => {
    const { dance } = base;
    const g = engine.spec;
    const beat = [...dance.editableBeatFrames].find((f) => ownerWindow(f, g) === 1)!;
    const offered = await dance.alternatives(beat, alternativeDrawSeeds(SEED, beat, 1));
    const pose = quantizePose(offered.mirror);
    await dance.setEdits([{ window: 1, beatFrame: beat, choice: { pose }, locked: true }]);
    // Pinned at its beat; the pose's 16-bit quantization is all that is left.
    expect(meanBoneAngle((await dance.alternatives(beat, [])).current, offered.mirror)).toBeLessThan(0.01);
    await dance.setEdits([]);
  }, 120_000);

  test('an edit after its alternatives were shown runs BPS only where the seed changed (the re-seeded window)', async () => {
    const { dance, motion } = base;
    const g = engine.spec;
    const bps = (engine as unknown as { sessions: Record<'bps', ModelSession> }).sessions.bps;
    const run = bps.run.bind(bps);
    let calls = 0;
    bps.run = (feeds) => {
      calls++;
      return run(feeds);
    };
    try {
      const beat = [...dance.editableBeatFrames].find((f) => ownerWindow(f, g) === 4)!;
      const seeds = [9001, 9002, 9003, 9004]; // draws no other test asked for
      await dance.alternatives(beat, seeds);
      expect(calls).toBe(4); // the four draws; the dance's own poses were kept from generating it
      calls = 0;
      await dance.setEdits([{ window: 4, beatFrame: beat, choice: { drawSeed: seeds[2] }, locked: false }]);
      expect(calls).toBe(1); // window 5, re-seeded by the edit
      const edited = motion.positions.slice();
      // The cache changes nothing: the same edit on a dance that never showed alternatives.
      const fresh = await openDance([{ window: 4, beatFrame: beat, choice: { drawSeed: seeds[2] }, locked: false }]);
      expect(changedFrames(fresh.motion.positions, edited)).toEqual([]);
      calls = 0;
      await dance.setEdits([]);
      expect(calls).toBe(0);
      expect(changedFrames(baseline, motion.positions)).toEqual([]);
    } finally {
      bps.run = run;
    }
  }, 120_000);

  test('npm run dance -- --edits reproduces the edited dance from the saved edits file', async () => {
    const { dance } = base;
    const g = engine.spec;
    const picks = [...dance.editableBeatFrames].filter((_, i) => i % 11 === 5);
    const edits: DanceEdits = picks.map((f, i) => ({ window: ownerWindow(f, g), beatFrame: f, choice: i % 2 ? 'mirror' : { drawSeed: 77 + i }, locked: false }));
    const expected = (await openDance(edits)).motion;
    const dir = mkdtempSync(path.join(tmpdir(), 'dance-edits-'));
    const file = path.join(dir, 'edits.json');
    writeFileSync(file, writeEditsFile(SEED, expected.positions.length / (joints * 3), edits));
    const run = promisify(execFile);
    const tsx = path.join(repoRoot, 'node_modules/.bin/tsx');
    const cli = path.join(repoRoot, 'web/cli/dance.ts');
    const { stderr } = await run(tsx, [cli, songFile, '--seed', String(SEED), '--edits', file, '--out', path.join(dir, 'd.json')], { cwd: repoRoot });
    expect(stderr).toMatch(new RegExp(`applied ${edits.length} beat edits`));
    const json = JSON.parse(readFileSync(path.join(dir, 'd.json'), 'utf8')) as DanceJson;
    let worst = 0;
    json.positions.forEach((frame, f) => frame.forEach((p, j) => p.forEach((v, a) => {
      worst = Math.max(worst, Math.abs(v - expected.positions[(f * joints + j) * 3 + a]));
    })));
    expect(worst).toBeLessThanOrEqual(5e-6 + 1e-7); // the JSON's 5 decimals
    // Wrong seed, wrong song, not an edits file: each says what to do.
    const fails = async (args: string[]): Promise<string> => {
      try {
        await run(tsx, [cli, songFile, '--out', path.join(dir, 'x.json'), ...args], { cwd: repoRoot });
      } catch (error) {
        return (error as { stderr: string }).stderr;
      }
      throw new Error('the CLI accepted bad edits');
    };
    expect(await fails(['--seed', '4', '--edits', file])).toMatch(/edits of the dance with seed 3; run with --seed 3/);
    writeFileSync(path.join(dir, 'other.json'), writeEditsFile(SEED, 999, edits));
    expect(await fails(['--seed', '3', '--edits', path.join(dir, 'other.json')])).toMatch(/made on a song of 999 frames.*Give the song the edits were made on/);
    writeFileSync(path.join(dir, 'junk.json'), '{"hello": 1}');
    expect(await fails(['--seed', '3', '--edits', path.join(dir, 'junk.json')])).toMatch(/not a DanceAnyWay edits file/);
  }, 300_000);
});
