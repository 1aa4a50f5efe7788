// The shipped networks (public/models) on the project's songs, through the Node engine:
// the motion has no burst locked to a position in the generation window. Such a burst
// once came from the RPS discriminator (MODEL_CARD.md, "Discriminator"): every window's
// frames 65–69 moved ~12× faster than the rest, and the next window started from them.
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import path from 'node:path';
import { analyzeFile } from '../../../web/audio/analyze-file.ts';
import type { AudioAnalysis } from '../../../web/audio/analyze.ts';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { silenceFeatures } from '../../../web/generation/silence.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { jointSpeeds } from './motion-stats.ts';

const SONGS = ['groove-120', 'waltz-90', 'tempo-jump'];
const SEEDS = [0, 1, 2, 3];
/** Bound on max/median over the phases: the shipped set measures 1.44; the set committed before the discriminator fix (bursts at window frames 65–69) measured 3.83. */
const MAX_PHASE_RATIO = 2.5;

let engine: GenerationEngine;
let songs: AudioAnalysis[];
let silence: Awaited<ReturnType<typeof silenceFeatures>>;
let hop: number;
let joints: number;

beforeAll(async () => {
  const models = await loadModelSet(folderModelSource(path.join(repoRoot, 'public/models')));
  hop = models.spec.hopFrames;
  joints = models.spec.joints.length;
  engine = await GenerationEngine.create(models);
  silence = await silenceFeatures();
  songs = await Promise.all(SONGS.map((name) => analyzeFile(path.join(repoRoot, `public/songs/${name}.mp3`))));
}, 180_000);
afterAll(async () => {
  await engine?.dispose();
});

const median = (values: readonly number[]): number => {
  const sorted = [...values].sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  return sorted.length % 2 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
};

describe('the shipped models on the project songs', () => {
  test('no position in the 5 s window hop moves much faster than the others', async () => {
    // Frame t ≥ hop sits at phase t mod hop of the window hop: the seed and the new frames
    // of every window fall on the same phases, so a position-locked burst stands out.
    const sums = new Float64Array(hop);
    const counts = new Float64Array(hop);
    for (const song of songs) {
      for (const seed of SEEDS) {
        const dance = await engine.generate(song, { seed, silenceFeatures: silence });
        expect(dance.complete).toBe(true);
        const speeds = jointSpeeds(dance.positions, dance.frameCount, joints);
        for (let t = hop; t < dance.frameCount; t++) {
          expect(Number.isFinite(speeds[t])).toBe(true);
          sums[t % hop] += speeds[t];
          counts[t % hop] += 1;
        }
      }
    }
    const profile = Array.from(sums, (s, p) => s / counts[p]);
    const typical = median(profile);
    expect(typical).toBeGreaterThan(0.005); // it dances: ≥ 5 cm/s mean joint speed at 10 fps
    const worst = Math.max(...profile);
    expect(worst / typical, `per-phase mean joint speed (m/frame): ${profile.map((v) => v.toFixed(3)).join(' ')}`).toBeLessThan(MAX_PHASE_RATIO);
  }, 300_000);
});
