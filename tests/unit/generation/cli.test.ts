// `npm run dance` end to end on a demo song: real decoding, analysis, networks, export.
import { beforeAll, expect, test } from 'vitest';
import { execFile } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { promisify } from 'node:util';
import { repoRoot } from '../../helpers/browser.ts';
import { bvhFramePositions, parseBvh } from '../../../web/motion/bvh.ts';
import { JOIN_EASE_FRAMES } from '../../../web/motion/grounding.ts';
import { parseDanceArgs } from '../../../web/cli/dance.ts';
import type { DanceJson } from '../../../web/motion/export-json.ts';

import { buildTempoWarp, type TempoWarpSpec } from '../../../web/generation/tempo-warp.ts';
import { beatFramesOf } from '../../../web/generation/window.ts';

const run = promisify(execFile);
const song = path.join(repoRoot, 'public/songs/groove-120.mp3');
const tsx = path.join(repoRoot, 'node_modules/.bin/tsx');
const cli = path.join(repoRoot, 'web/cli/dance.ts');
let dir: string;
let json: DanceJson;
let stderr: string;

beforeAll(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'dance-cli-'));
  ({ stderr } = await run(tsx, [cli, song, '--out', path.join(dir, 'd.json'), '--seed', '7'], { cwd: repoRoot }));
  json = JSON.parse(readFileSync(path.join(dir, 'd.json'), 'utf8')) as DanceJson;
}, 180_000);

test('JSON: fps, joint names, parents, positions (frames × joints × xyz, metres) and beats', () => {
  expect(json.fps).toBe(10);
  expect(json.joints).toHaveLength(23);
  expect(json.joints[2]).toBe('spine');
  expect(json.parents[2]).toBe(-1);
  expect(json.positions).toHaveLength(Math.ceil(json.durationSeconds * 10 - 1e-9));
  expect(json.positions.every((f) => f.length === 23 && f.every((p) => p.length === 3 && p.every(Number.isFinite)))).toBe(true);
  // The demo song is 120 BPM: a beat every 0.5 s.
  expect(json.beats.length).toBeGreaterThan(50);
  expect(json.beats[10] - json.beats[9]).toBeCloseTo(0.5, 1);
  expect(stderr).toMatch(/backend wasm \(not used: webgpu: WebGPU is not available under Node/);
});

test('BVH of the same song and seed reproduces the JSON positions', async () => {
  await run(tsx, [cli, song, '--out', path.join(dir, 'd.bvh'), '--seed', '7'], { cwd: repoRoot });
  const clip = parseBvh(readFileSync(path.join(dir, 'd.bvh'), 'utf8'));
  expect(clip.frames).toHaveLength(json.positions.length);
  let worst = 0;
  let lowestWorst = 0;
  const feet = new Set(['left_heel', 'left_toe', 'right_heel', 'right_toe']);
  // A window join is eased onto the floor over JOIN_EASE_FRAMES; with the shipped spec's
  // tempo warp the windows join on the warped grid, and a real frame reads two warped ones.
  const warpSpec = (JSON.parse(readFileSync(path.join(repoRoot, 'public/models/spec.json'), 'utf8')) as { tempoWarp?: TempoWarpSpec }).tempoWarp;
  const frames = json.positions.length;
  const warp = warpSpec ? buildTempoWarp(beatFramesOf(json.beats, 10, frames), frames, 10, warpSpec) : null;
  const easingWarped = (w: number): boolean => w >= 70 && (w - 70) % 50 < JOIN_EASE_FRAMES;
  const easing = (f: number): boolean => {
    if (!warp || warp.identity) return easingWarped(f);
    const w = Math.floor(warp.tau[f]);
    return easingWarped(w) || easingWarped(w + 1);
  };
  for (let f = 0; f < clip.frames.length; f += 10) {
    const world = bvhFramePositions(clip, f);
    let lowest = Infinity;
    clip.joints.forEach((joint, k) => {
      const j = json.joints.indexOf(joint.name);
      const got = j === 2 ? world[k].position : world[k].tail;
      for (let a = 0; a < 3; a++) worst = Math.max(worst, Math.abs(got[a] - json.positions[f][j][a]));
      if (feet.has(joint.name)) lowest = Math.min(lowest, got[1]);
    });
    if (!easing(f)) lowestWorst = Math.max(lowestWorst, Math.abs(lowest));
  }
  expect(worst).toBeLessThan(1e-3);
  // What Blender imports stands on its floor (z = 0 there, y = 0 here) in every frame but
  // the few after a window join: the lowest foot once sank to −0.195 m within 30 s.
  expect(lowestWorst).toBeLessThan(1e-3);
}, 180_000);

test('bad arguments say what is wrong', async () => {
  expect(() => parseDanceArgs([song])).toThrow(/--out <file> is required/);
  expect(() => parseDanceArgs([song, '--out', 'x', '--format', 'fbx'])).toThrow('unsupported --format "fbx". Should be one of: json, bvh');
  expect(() => parseDanceArgs([song, '--out', 'x', '--seed', '1.5'])).toThrow(/--seed must be an integer/);
  expect(parseDanceArgs([song, '--out', 'x.bvh']).format).toBe('bvh');
  const missing = await run(tsx, [cli, path.join(dir, 'nope.mp3'), '--out', path.join(dir, 'x.json')], { cwd: repoRoot }).catch((e: { code: number; stderr: string }) => e);
  expect(missing).toMatchObject({ code: 1 });
  expect((missing as { stderr: string }).stderr).toMatch(/does not exist\. Give the path of an mp3/);
}, 180_000);
