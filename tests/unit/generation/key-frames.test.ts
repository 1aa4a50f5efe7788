// Key poses half-way between beats (spec.json keySubdivision 2, bps.key_subdivision in
// training): the key frames from a window's beats, the same in TypeScript and in the
// Python evaluation, and the engine on a tiny model set against the Python reference.
// Fewer key poses for RPS (spec.json keyStride, loss.rps_key_thin in training): the same.
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { GenerationEngine } from '../../../web/generation/engine.ts';
import { loadModelSet } from '../../../web/generation/model-store.ts';
import { folderModelSource } from '../../../web/generation/node-source.ts';
import { beatCapOf, beatsInWindow, fillRepletionInput, keyFrames, thinBeats, windowKeyFrames } from '../../../web/generation/window.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { makeTinyModels, maxAbsDifference, referencePositions, requirePython, syntheticSong } from './fixtures.ts';

describe('key frames', () => {
  test('the beats, and with subdivision 2 the frame half-way between each two', () => {
    expect(keyFrames([22, 27, 32, 33, 40], 1)).toEqual([22, 27, 32, 33, 40]);
    // 27 → 32: ⌊59 / 2⌋ = 29; 32 → 33 has no frame between; 33 → 40: 36.
    expect(keyFrames([22, 27, 32, 33, 40], 2)).toEqual([22, 24, 27, 29, 32, 33, 36, 40]);
    expect(keyFrames([], 2)).toEqual([]);
    expect(keyFrames([5], 2)).toEqual([5]);
    expect(beatCapOf(40, 2)).toBe(20);
    expect(beatCapOf(20, 1)).toBe(20);
  });

  test('a window\'s keys from all its beats: thinned by stride to the tokens, then subdivided, as the whole-song runner does', () => {
    // 30 beats every 2 frames (a live window at 300 BPM): 20 tokens hold every other beat.
    const fast = Array.from({ length: 30 }, (_, i) => 2 * i + 5);
    expect(thinBeats(fast, 20)).toEqual(fast.filter((_, i) => i % 2 === 0));
    expect(windowKeyFrames(fast, 20, 1)).toEqual(fast.filter((_, i) => i % 2 === 0));
    // With subdivision 2 the 40 tokens hold 20 beats (every other one) and the frames between.
    expect(windowKeyFrames(fast, 40, 2)).toEqual(keyFrames(fast.filter((_, i) => i % 2 === 0), 2));
    // The same as the whole-song path on the song's frames.
    const song = Int32Array.from(fast.map((f) => f + 150));
    const g = { windowFrames: 70, seedFrames: 20, hopFrames: 50, maxBeats: 20 };
    expect(windowKeyFrames(fast, 40, 2)).toEqual(keyFrames(beatsInWindow(song, 150, g), 2));
    expect(windowKeyFrames([3, 9], 20, 2)).toEqual([3, 6, 9]);
  });

  test('the Python evaluation (eval/generate.py window_keys) makes the same keys', () => {
    let state = 7;
    const rand = (): number => ((state = (state * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
    const songs = Array.from({ length: 20 }, () => {
      const beats: number[] = [];
      for (let f = Math.floor(rand() * 6); f < 400; f += 1 + Math.floor(rand() * 9)) beats.push(f);
      return beats;
    });
    const starts = [0, 50, 100, 150, 300];
    const g = { windowFrames: 70, seedFrames: 20, hopFrames: 50, maxBeats: 40 };
    const ours = songs.map((beats) => starts.map((s) => keyFrames(beatsInWindow(Int32Array.from(beats), s, { ...g, maxBeats: beatCapOf(40, 2) }), 2)));
    const script = [
      'import json, sys, numpy as np',
      `sys.path.insert(0, ${JSON.stringify(path.join(repoRoot, 'models'))})`,
      'from danceanyway.eval.generate import window_keys',
      'songs, starts = json.loads(sys.stdin.read())',
      'print(json.dumps([[window_keys(np.array(b), s, 70, 40, 2).tolist() for s in starts] for b in songs]))',
    ].join('\n');
    const theirs = JSON.parse(execFileSync(requirePython(), ['-c', script], { input: JSON.stringify([songs, starts]), encoding: 'utf8' }));
    expect(theirs).toEqual(ours);
    // Dense beats (over 20 in the window) keep every other beat first, so the keys fit 40 tokens.
    expect(ours.flat().every((keys) => keys.length <= 40)).toBe(true);
    expect(ours.flat().some((keys) => keys.length > 20)).toBe(true);
  });
});

describe('the engine with keySubdivision 2 (tiny models)', () => {
  let folder = '';
  let engine: GenerationEngine;
  beforeAll(async () => {
    folder = makeTinyModels(['--key-subdivision', '2']);
    engine = await GenerationEngine.create(await loadModelSet(folderModelSource(folder)));
  }, 120_000);
  afterAll(async () => {
    await engine?.dispose();
  });

  test('BPS is asked for a pose half-way between beats, and the Python reference gives the same dance', async () => {
    expect(engine.spec.keySubdivision).toBe(2);
    const song = syntheticSong(190, 100); // a beat every 6 frames
    const motion = await engine.generate(song, { seed: 4 });
    const reference = referencePositions(folder, song, 4);
    expect(reference.length).toBe(motion.positions.length);
    const worst = maxAbsDifference(reference, motion.positions);
    console.log(`keySubdivision 2: engine vs Python reference, max |Δ| = ${worst.toExponential(2)} m`);
    expect(worst).toBeLessThan(1e-3);
    // Half-beat keys change the dance (BPS gets other tokens), and a person still edits
    // only the music's beats: the editable frames are the beats past the seed, not the keys.
    const plain = await GenerationEngine.create(await loadModelSet(folderModelSource(makeTinyModels())));
    try {
      const a = await plain.generate(song, { seed: 4 });
      expect(maxAbsDifference(a.positions, motion.positions)).toBeGreaterThan(1e-3);
      const open = async (e: GenerationEngine): Promise<number[]> => {
        const m = e.createMotion(song);
        const dance = e.openDance(song, m, { seed: 4, silenceFeatures: new Float32Array(73) });
        for await (const _window of dance.generate([])) {
          // frames land in m
        }
        return [...dance.editableBeatFrames].sort((x, y) => x - y);
      };
      const [keyed, beatsOnly] = await Promise.all([open(engine), open(plain)]);
      expect(keyed.length).toBeGreaterThan(10);
      expect(keyed).toEqual(beatsOnly);
    } finally {
      await plain.dispose();
    }
  });
});

describe('keyStride: RPS given every k-th key pose after the seed', () => {
  const g = { windowFrames: 70, seedFrames: 20, hopFrames: 50, maxBeats: 20 };
  const bones = 2;
  const given = (stride: number, always: number[] = []): number[] => {
    const beats = [4, 12, 21, 27, 33, 40, 46, 52, 60, 66];
    const beatPoses = Float32Array.from({ length: beats.length * bones * 3 }, (_, i) => 1 + i);
    const seed = new Float32Array(g.seedFrames * bones * 3).fill(-1);
    const poses = new Float32Array(g.windowFrames * bones * 3);
    const mask = new Float32Array(g.windowFrames);
    fillRepletionInput(seed, beats, beatPoses, bones, g, poses, mask, stride, always);
    const frames = [...mask.keys()].filter((t) => mask[t] === 1 && t >= g.seedFrames);
    // X holds exactly the given frames' BPS poses (and zeros elsewhere after the seed).
    for (let t = g.seedFrames; t < g.windowFrames; t++) {
      const x = poses.subarray(t * bones * 3, (t + 1) * bones * 3);
      const i = beats.indexOf(t);
      expect([...x]).toEqual(frames.includes(t) ? [...beatPoses.subarray(i * bones * 3, (i + 1) * bones * 3)] : [0, 0, 0, 0, 0, 0]);
    }
    expect([...mask.subarray(0, g.seedFrames)].every((m) => m === 1)).toBe(true);
    return frames;
  };

  test('every beat at stride 1, every other from the first after the seed at stride 2, edited beats always', () => {
    expect(given(1)).toEqual([21, 27, 33, 40, 46, 52, 60, 66]);
    expect(given(2)).toEqual([21, 33, 46, 60]);
    expect(given(3)).toEqual([21, 40, 60]);
    // An edited beat is given even where the stride would leave it out; the others stay put.
    expect(given(2, [40])).toEqual([21, 33, 40, 46, 60]);
  });

  describe('the engine with keyStride 2 (tiny models)', () => {
    let folder = '';
    let engine: GenerationEngine;
    beforeAll(async () => {
      folder = makeTinyModels(['--key-stride', '2']);
      engine = await GenerationEngine.create(await loadModelSet(folderModelSource(folder)));
    }, 120_000);
    afterAll(async () => {
      await engine?.dispose();
    });

    test('the Python reference gives the same dance, and it differs from every key given', async () => {
      expect(engine.spec.keyStride).toBe(2);
      const song = syntheticSong(190, 100);
      const motion = await engine.generate(song, { seed: 4 });
      const reference = referencePositions(folder, song, 4);
      expect(reference.length).toBe(motion.positions.length);
      const worst = maxAbsDifference(reference, motion.positions);
      console.log(`keyStride 2: engine vs Python reference, max |Δ| = ${worst.toExponential(2)} m`);
      expect(worst).toBeLessThan(1e-3);
      const plain = await GenerationEngine.create(await loadModelSet(folderModelSource(makeTinyModels())));
      try {
        expect(maxAbsDifference((await plain.generate(song, { seed: 4 })).positions, motion.positions)).toBeGreaterThan(1e-3);
      } finally {
        await plain.dispose();
      }
    });
  });
});
