// The benchmarks' BAS (bench/beat-alignment.ts) against models/danceanyway/eval/metrics.py
// itself on the same motions: motion beats equal, scores equal to float precision.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { beatAlignScores, gaussianFilter1d, motionBeatFrames } from '../../../bench/beat-alignment.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { requirePython } from '../generation/fixtures.ts';
import { GaussianNoise } from '../../../web/generation/prng.ts';

const JOINTS = 23;
const FPS = 10;

/** A swaying motion with a beat every `periodFrames` (speed dips there) and noise on top. */
function motion(frames: number, periodFrames: number, seed: number): Float32Array {
  const noise = new GaussianNoise(seed);
  const jitter = new Float32Array(frames * JOINTS * 3);
  noise.fill(jitter);
  const out = new Float32Array(frames * JOINTS * 3);
  for (let t = 0; t < frames; t++) {
    const phase = (2 * Math.PI * t) / periodFrames;
    for (let j = 0; j < JOINTS; j++) {
      const i = (t * JOINTS + j) * 3;
      out[i] = 0.2 * Math.cos(phase) * (1 + j / JOINTS) + 0.01 * jitter[i];
      out[i + 1] = 1 + 0.05 * Math.sin(2 * phase) + 0.01 * jitter[i + 1];
      out[i + 2] = 0.01 * t + 0.01 * jitter[i + 2];
    }
  }
  return out;
}

const PYTHON = `
import json, sys
import numpy as np
from scipy.ndimage import gaussian_filter1d
from danceanyway.eval.metrics import BeatConfig, beat_align_score, motion_beats, beat_alignment
case = json.load(open(sys.argv[1]))
out = []
for c in case:
    p = np.asarray(c["positions"], dtype=np.float32).reshape(-1, ${JOINTS}, 3)
    cfg = BeatConfig(fps=${FPS})
    beats = motion_beats(p, cfg)
    music = np.asarray(c["music"])
    inside = music[(music >= 0) & (music < p.shape[0])]
    out.append({"motionBeats": beats.tolist(), "bas": beat_align_score(p, music, cfg),
                "reverse": beat_alignment(beats, inside, cfg.align_sigma_frames) if beats.size else 0.0,
                "smoothed": gaussian_filter1d(np.asarray(c["raw"], dtype=np.float64), 0.8333333333333334).tolist()})
print(json.dumps(out))
`;

describe('beat alignment score (metrics.py)', () => {
  it('motion beats, BAS and the reverse score equal metrics.py on the same motions', () => {
    const cases = [
      { positions: motion(120, 5, 1), music: [0, 5, 10, 15, 20, 25, 30, 40, 55, 60, 80, 100, 119, 125] },
      { positions: motion(80, 7, 2), music: [3, 10, 17, 24, 31, 38, 45, 52, 59, 66, 73] },
      { positions: motion(40, 4, 3), music: [2, 9, 11, 30] },
    ];
    const raw = Array.from({ length: 30 }, (_, i) => Math.sin(i * 0.7) + (i % 3));
    const dir = mkdtempSync(path.join(tmpdir(), 'bas-'));
    try {
      const file = path.join(dir, 'cases.json');
      writeFileSync(file, JSON.stringify(cases.map((c) => ({ positions: Array.from(c.positions), music: c.music, raw }))));
      const stdout = execFileSync(requirePython(), ['-c', PYTHON, file], { env: { ...process.env, PYTHONPATH: path.join(repoRoot, 'models') }, encoding: 'utf8' });
      const expected = JSON.parse(stdout) as { motionBeats: number[]; bas: number; reverse: number; smoothed: number[] }[];
      expect(Array.from(gaussianFilter1d(Float64Array.from(raw), 5 / 6))).toEqual(expected[0].smoothed.map((v) => expect.closeTo(v, 12)));
      cases.forEach((c, i) => {
        expect(motionBeatFrames(c.positions, JOINTS, FPS)).toEqual(expected[i].motionBeats);
        const scores = beatAlignScores(c.positions, JOINTS, c.music, FPS);
        expect(scores.bas).toBeCloseTo(expected[i].bas, 9);
        expect(scores.motionToMusic).toBeCloseTo(expected[i].reverse, 9);
        expect(scores.motionBeats).toBeGreaterThan(2);
      });
      // Music on the dance's own motion beats scores 1; music halfway between them, low.
      const beats = expected[0].motionBeats;
      expect(beatAlignScores(cases[0].positions, JOINTS, beats, FPS).bas).toBe(1);
      const between = beats.slice(1).map((b, k) => (b + beats[k]) / 2).filter((m, k) => beats[k + 1] - beats[k] >= 2);
      expect(beatAlignScores(cases[0].positions, JOINTS, between, FPS).bas).toBeLessThan(0.2);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });
});
