// Live mode's generation with the shipped networks under Node (onnxruntime WASM): windows
// asked for one at a time, each seeded by the previous one's end or by the 2 s before a
// cut; the dance is continuous across both kinds of join, and the same seed repeats.
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import path from 'node:path';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { LiveDanceSession, type LiveWindowResult } from '../../../web/generation/live-session.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { GaussianNoise } from '../../../web/generation/prng.ts';
import { footPointIndices, JOIN_EASE_FRAMES } from '../../../web/motion/grounding.ts';
import { repoRoot } from '../../helpers/browser.ts';

let engine: GenerationEngine;

beforeAll(async () => {
  engine = await GenerationEngine.create(await loadModelSet(folderModelSource(path.join(repoRoot, 'public/models'))));
}, 300_000);
afterAll(async () => {
  await engine?.dispose();
});

function features(seed: number): Float32Array {
  const out = new Float32Array(70 * 73);
  new GaussianNoise(seed).fill(out);
  return out;
}

/** Largest joint displacement between two consecutive frames (metres). */
function jump(a: LiveWindowResult, aFrame: number, b: LiveWindowResult, bFrame: number): number {
  const J3 = engine.spec.joints.length * 3;
  const pa = a.positions.subarray((aFrame - a.startFrame) * J3, (aFrame - a.startFrame + 1) * J3);
  const pb = b.positions.subarray((bFrame - b.startFrame) * J3, (bFrame - b.startFrame + 1) * J3);
  let worst = 0;
  for (let j = 0; j < J3; j += 3) worst = Math.max(worst, Math.hypot(pa[j] - pb[j], pa[j + 1] - pb[j + 1], pa[j + 2] - pb[j + 2]));
  return worst;
}

/** Per frame of a window, the height of its lowest foot point (metres). */
function lowestFoot(w: LiveWindowResult): number[] {
  const J3 = engine.spec.joints.length * 3;
  const feet = footPointIndices({ jointNames: engine.spec.joints });
  return Array.from({ length: w.frameCount }, (_, f) => Math.min(...feet.map((j) => w.positions[f * J3 + j * 3 + 1])));
}

async function run(session: LiveDanceSession): Promise<LiveWindowResult[]> {
  const beats = [3, 8, 13, 18, 23, 28, 33, 38, 43, 48, 53, 58, 63, 68];
  const first = await session.window({ firstNewFrame: 10, audio: features(1), beats });
  expect(session.windowStart(80)).toBe(60);
  const next = await session.window({ firstNewFrame: 80, audio: features(2), beats });
  const cut = await session.window({ firstNewFrame: 100, audio: features(3), beats: [0, 6, 12, 18, 24, 30, 36, 42, 48, 54, 60, 66] });
  return [first, next, cut];
}

describe('LiveDanceSession', () => {
  test('windows tile from the first new frame; joins (end and cut) are continuous; frames on the floor; same seed, same dance', async () => {
    const [first, next, cut] = await run(new LiveDanceSession(engine, 5, 0));
    expect([first.startFrame, first.frameCount]).toEqual([10, 70]);
    expect([next.startFrame, next.frameCount]).toEqual([80, 50]);
    expect([cut.startFrame, cut.frameCount]).toEqual([100, 50]);
    // Joins move like an ordinary frame step: no more than the window's own largest step
    // (random features make a lively dance: steps inside a window up to 0.36 m; joins 0.09 and
    // 0.15 m with the shipped networks of 18 December; a window not seeded from the frames
    // shown would jump about 0.5 m, eval extra (d)).
    let largest = 0;
    for (let f = 11; f < 80; f++) largest = Math.max(largest, jump(first, f - 1, first, f));
    console.info(`largest step inside a window ${largest.toFixed(3)} m; at the end join ${jump(first, 79, next, 80).toFixed(3)} m; at the cut ${jump(next, 99, cut, 100).toFixed(3)} m`);
    expect(jump(first, 79, next, 80)).toBeLessThan(largest);
    expect(jump(next, 99, cut, 100)).toBeLessThan(largest);
    // On the floor as a whole song's frames are (motion/grounding.ts): exactly once a join has eased in.
    for (const [i, w] of [first, next, cut].entries()) {
      const heights = lowestFoot(w);
      const settled = i === 0 ? heights : heights.slice(JOIN_EASE_FRAMES);
      expect(Math.max(...settled.map(Math.abs))).toBeLessThan(1e-5);
      expect(Math.max(...heights.map(Math.abs))).toBeLessThan(0.06);
    }
    const again = await run(new LiveDanceSession(engine, 5, 0));
    expect(again[2].positions).toEqual(cut.positions);
    const other = await run(new LiveDanceSession(engine, 6, 0));
    expect(other[2].positions).not.toEqual(cut.positions);
  }, 300_000);

  test('a cut into the first window before its 2 s are through (music just after Listen): seeded by the seed bank and the frames so far, continuous', async () => {
    const session = new LiveDanceSession(engine, 5, 0);
    const first = await session.window({ firstNewFrame: 10, audio: features(1), beats: [3, 15, 27, 39, 51, 63] });
    const cut = await session.window({ firstNewFrame: 14, audio: features(2), beats: [0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65] });
    expect([cut.startFrame, cut.frameCount]).toEqual([14, 50]);
    // The join moves like the first window's own steps there (random features: a lively start; measured 0.151 m against 0.117-0.236 m).
    const ownSteps = [11, 12, 13, 14, 15].map((f) => jump(first, f - 1, first, f));
    console.info(`cut 4 frames into the first window: join ${jump(first, 13, cut, 14).toFixed(3)} m; the first window's own steps there ${ownSteps.map((d) => d.toFixed(3)).join(' ')} m`);
    expect(jump(first, 13, cut, 14)).toBeLessThan(Math.max(...ownSteps));
    expect(Math.max(...lowestFoot(cut).slice(JOIN_EASE_FRAMES).map(Math.abs))).toBeLessThan(1e-5);
    // The next window after the cut tiles on as usual.
    const next = await session.window({ firstNewFrame: 64, audio: features(3), beats: [2, 7, 12] });
    expect([next.startFrame, next.frameCount]).toEqual([64, 50]);
    expect(jump(cut, 63, next, 64)).toBeLessThan(0.15);
  }, 300_000);

  test('bad requests get a clear error', async () => {
    const session = new LiveDanceSession(engine, 0, 0);
    await expect(session.window({ firstNewFrame: 0, audio: new Float32Array(10), beats: [] })).rejects.toThrow(/70 × 73/);
    await expect(session.window({ firstNewFrame: -1, audio: features(1), beats: [] })).rejects.toThrow(/firstNewFrame/);
    expect(() => new LiveDanceSession(engine, 0, 10_000)).toThrow(/out of range/);
  });
});
