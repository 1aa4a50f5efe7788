// Feet and floor in what the engine outputs (issue 16, item 4): a 3-minute project song
// through the Node engine with the shipped networks. Before grounding (web/motion/
// grounding.ts) the lowest foot sank 1.8 m over the song (10-s means −0.04 … −1.86 m,
// 2–4 % of frames within 3 cm of the floor) and the character hovered above its floor.
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import path from 'node:path';
import { SkinnedMesh, Vector3 } from 'three';
import { analyzeSamples } from '../../../web/audio/analyze.ts';
import { CharacterAnimator } from '../../../web/character/animator.ts';
import { createDefaultCharacter } from '../../../web/character/default-character.ts';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { silenceFeatures } from '../../../web/generation/silence.ts';
import { floorMetrics, lowestFootHeights } from '../../../web/motion/floor-metrics.ts';
import { JOIN_EASE_FRAMES } from '../../../web/motion/grounding.ts';
import { buildTempoWarp, type TempoWarp } from '../../../web/generation/tempo-warp.ts';
import { beatFramesOf } from '../../../web/generation/window.ts';
import type { DanceMotion } from '../../../web/motion/types.ts';
import { longSong, renderSong } from '../../../scripts/songs/index.ts';
import { repoRoot } from '../../helpers/browser.ts';

const SONG_SECONDS = 180;
const SEEDS = [0, 1];
/**
 * The real dancers' planted-foot creep: mean horizontal speed of foot points within 3 cm
 * of the floor and slower than 0.3 m/s, median over the 38 Dance with Melody sequences
 * with audio (models/danceanyway/eval/floor.py, floor = rolling_floor), measured
 * 2026-12-17. Tests must not read the capture, so the number is written here.
 */
const DATA_CONTACT_SLIDING_MPS = 0.1;

let engine: GenerationEngine;
const dances: DanceMotion[] = [];
/** The shipped spec's tempo warp of the song (null without one): windows join on its grid. */
let warp: TempoWarp | null = null;

beforeAll(async () => {
  const song = renderSong(longSong(SONG_SECONDS, { sampleRateHz: 22050, channelCount: 1 }));
  const [features, models, silence] = await Promise.all([
    analyzeSamples(song.channels[0], song.sampleRateHz),
    loadModelSet(folderModelSource(path.join(repoRoot, 'public/models'))),
    silenceFeatures(),
  ]);
  engine = await GenerationEngine.create(models);
  for (const seed of SEEDS) dances.push(await engine.generate(features, { seed, silenceFeatures: silence }));
  const frames = dances[0].frameCount;
  if (models.spec.tempoWarp) warp = buildTempoWarp(beatFramesOf(features.beatTimesSeconds, 10, frames), frames, 10, models.spec.tempoWarp);
}, 300_000);

/** The first real frame that reads warped frame w or later (w itself without a warp). */
const realFrameOf = (w: number): number => {
  if (!warp || warp.identity) return w;
  let n = 0;
  while (n < warp.realFrames && warp.tau[n] < w) n++;
  return n;
};
afterAll(async () => {
  await engine?.dispose();
});

describe('the shipped models over a 3-minute song: feet on the floor', () => {
  test('the lowest foot stays on y = 0, without drift, and planted feet slide no more than the data', () => {
    for (const [i, dance] of dances.entries()) {
      expect(dance.complete).toBe(true);
      expect(dance.frameCount).toBe(SONG_SECONDS * 10);
      const m = floorMetrics(dance);
      console.log(`seed ${SEEDS[i]}: ${(100 * m.nearFloorShare).toFixed(1)} % of frames within 3 cm, 10-s means ${m.blockMeansMetres.map((v) => v.toFixed(3)).join(' ')} m, ` +
        `sliding ${m.slidingMetresPerSecond.toFixed(3)} m/s, planted ${m.contactSlidingMetresPerSecond.toFixed(3)} m/s (data ${DATA_CONTACT_SLIDING_MPS})`);
      expect(m.nearFloorShare).toBeGreaterThanOrEqual(0.9);
      expect(m.blockMeansMetres).toHaveLength(18);
      for (const mean of m.blockMeansMetres) expect(Math.abs(mean)).toBeLessThanOrEqual(0.03);
      expect(m.contactShare).toBeGreaterThan(0.2); // there are contacts to judge
      expect(m.contactSlidingMetresPerSecond).toBeLessThanOrEqual(DATA_CONTACT_SLIDING_MPS);
    }
  });

  test('no pops where windows join: the root steps there like anywhere else', () => {
    const dance = dances[0];
    const J = dance.skeleton.jointNames.length;
    const root = dance.skeleton.parents.indexOf(-1);
    const p = dance.positions;
    const steps: number[] = [];
    for (let f = 1; f < dance.frameCount; f++) {
      const a = ((f - 1) * J + root) * 3;
      const b = (f * J + root) * 3;
      steps.push(Math.hypot(p[b] - p[a], p[b + 1] - p[a + 1], p[b + 2] - p[a + 2]));
    }
    // Window k ≥ 1 keeps frames 50k + 20 onwards: the join is the step into frame 50k + 20
    // (of the tempo-warped grid, when the spec has one: the real frame that first reads it).
    const joins = new Set<number>();
    for (let w = 70; realFrameOf(w) < dance.frameCount; w += 50) joins.add(realFrameOf(w));
    const atJoins = [...joins].map((f) => steps[f - 1]);
    const elsewhere = steps.filter((_, i) => !joins.has(i + 1)).sort((x, y) => x - y);
    const p99 = elsewhere[Math.floor(0.99 * (elsewhere.length - 1))];
    const median = (v: number[]) => [...v].sort((x, y) => x - y)[v.length >> 1];
    const rise = (f: number) => Math.abs(p[(f * J + root) * 3 + 1] - p[((f - 1) * J + root) * 3 + 1]);
    const riseAtJoins = median([...joins].map(rise));
    const riseElsewhere = median(steps.map((_, i) => i + 1).filter((f) => !joins.has(f)).map(rise));
    console.log(`root step at joins: max ${Math.max(...atJoins).toFixed(4)} m; elsewhere p99 ${p99.toFixed(4)}, max ${elsewhere[elsewhere.length - 1].toFixed(4)} m; ` +
      `vertical, median: ${riseAtJoins.toFixed(4)} m at joins, ${riseElsewhere.toFixed(4)} m elsewhere`);
    expect(Math.max(...atJoins)).toBeLessThanOrEqual(elsewhere[elsewhere.length - 1]);
    // Grounded at once, the networks' pose jump at a join made the body hop: 0.0216 m median
    // against 0.0039 m elsewhere. Eased in (JOIN_EASE_FRAMES), it steps like elsewhere.
    expect(riseAtJoins).toBeLessThan(1.5 * riseElsewhere);
    const heights = lowestFootHeights(dance);
    for (let w = 70; realFrameOf(w + JOIN_EASE_FRAMES) + 1 < dance.frameCount; w += 50) {
      expect(Math.abs(heights[realFrameOf(w + JOIN_EASE_FRAMES)])).toBeLessThan(1e-6);
    }
  });

  test('the character stands on the stage floor (world y = 0) all song long, as the app, its shadow and the GLB show it', () => {
    const character = createDefaultCharacter(dances[0].skeleton);
    const animator = new CharacterAnimator(character, dances[0]);
    let mesh: SkinnedMesh | null = null;
    character.object.traverse((o) => {
      if (o instanceof SkinnedMesh) mesh = o;
    });
    const body = mesh as SkinnedMesh | null;
    if (!body) throw new Error('the default character has no skinned mesh');
    // The sole: vertices below the ankles at rest.
    const position = body.geometry.getAttribute('position');
    const feet: number[] = [];
    for (let i = 0; i < position.count; i++) if (position.getY(i) < 0.12) feet.push(i);
    expect(feet.length).toBeGreaterThan(20);
    const v = new Vector3();
    const soles: number[] = [];
    for (let t = 0; t <= SONG_SECONDS - 0.5; t += 0.25) {
      animator.update(t);
      body.updateMatrixWorld(true);
      let lowest = Infinity;
      for (const i of feet) lowest = Math.min(lowest, body.getVertexPosition(i, v).applyMatrix4(body.matrixWorld).y);
      soles.push(lowest);
    }
    const near = soles.filter((y) => Math.abs(y) <= 0.03).length / soles.length;
    const block = 40; // 10 s of 0.25 s samples
    const means: number[] = [];
    for (let b = 0; b + block <= soles.length; b += block) means.push(soles.slice(b, b + block).reduce((a, y) => a + y, 0) / block);
    console.log(`character's lowest sole point: ${(100 * near).toFixed(1)} % of samples within 3 cm of the floor; 10-s means ${means.map((y) => y.toFixed(3)).join(' ')} m`);
    expect(near).toBeGreaterThanOrEqual(0.9);
    for (const mean of means) expect(Math.abs(mean)).toBeLessThanOrEqual(0.03);
    character.dispose();
  });
});
