// The edit list as data: its link form, its file, its checks against the song, and the
// mirrored pose (pure functions; the engine's use of them is edited-dance.test.ts).
import { describe, expect, test } from 'vitest';
import path from 'node:path';
import { readFileSync } from 'node:fs';
import {
  alternativeDrawSeeds, checkEdits, dequantizePose, editsFromUrl, editsToUrl, ownerWindow, parseEditsFile, quantizePose, withEdit,
  withoutEdit, writeEditsFile, type DanceEdits,
} from '../../../web/generation/edits.ts';
import { mirrorBoneMap, mirrorPose } from '../../../web/generation/mirror.ts';
import { parseGenerationSpec } from '../../../web/generation/spec.ts';
import { repoRoot } from '../../helpers/browser.ts';

const g = { windowFrames: 70, seedFrames: 20, hopFrames: 50, maxBeats: 20 };
const spec = parseGenerationSpec(JSON.parse(readFileSync(path.join(repoRoot, 'public/models/spec.json'), 'utf8')), 'spec.json');
const skeleton = { boneChildren: spec.boneChildren, leftRight: spec.leftRight, jointNames: spec.joints };
const boneOf = (name: string): number => spec.boneChildren.indexOf(spec.joints.indexOf(name));

/** A pose with every bone pointing somewhere different (unit vectors). */
function somePose(): Float32Array {
  const p = new Float32Array(spec.boneChildren.length * 3);
  for (let b = 0; b < spec.boneChildren.length; b++) {
    const v = [Math.sin(b * 1.3 + 0.2), Math.cos(b * 0.7) - 0.3, Math.sin(b * 2.1 + 1)];
    const n = Math.hypot(...v);
    p.set(v.map((x) => x / n), b * 3);
  }
  return p;
}

describe('edits', () => {
  test('a beat belongs to the window that keeps its frame after the seed; the opening seed has none', () => {
    expect(ownerWindow(19, g)).toBe(-1);
    expect(ownerWindow(20, g)).toBe(0);
    expect(ownerWindow(69, g)).toBe(0);
    expect(ownerWindow(70, g)).toBe(1);
    expect(ownerWindow(119, g)).toBe(1);
    expect(ownerWindow(120, g)).toBe(2);
  });

  test('the link form round-trips draws, mirrors, literal poses and locks', () => {
    const pose = quantizePose(somePose());
    const edits: DanceEdits = [
      { window: 0, beatFrame: 25, choice: { drawSeed: 4294967295 }, locked: false },
      { window: 1, beatFrame: 80, choice: 'mirror', locked: true },
      { window: 3, beatFrame: 175, choice: { pose }, locked: true },
    ];
    const text = editsToUrl(edits);
    expect(text).toMatch(/^[A-Za-z0-9_.-]+$/); // nothing URLSearchParams would escape
    expect(new URLSearchParams(`edits=${text}`).toString()).toBe(`edits=${text}`);
    const back = checkEdits(editsFromUrl(text), new Set([25, 80, 175]), g, pose.length);
    expect(back).toEqual(edits);
  });

  test('a malformed link value is refused, not half-read', () => {
    for (const bad of ['25x', '25d', 'abc', '25d1.', '25m.80q', '25pAAA!']) expect(editsFromUrl(bad), bad).toBeNull();
    expect(editsFromUrl('')).toEqual([]);
  });

  test('checks name the problem: a beat the song does not have, a wrong window, a duplicate, a bad choice', () => {
    const beats = new Set([25, 80]);
    expect(() => checkEdits([{ beatFrame: 26, choice: 'mirror' }], beats, g, 66)).toThrow(/no editable beat at frame 26 \(2\.6 s\).*another song/);
    expect(() => checkEdits([{ beatFrame: 80, window: 0, choice: 'mirror' }], beats, g, 66)).toThrow(/window 0 does not hold beat frame 80 \(window 1 does\)/);
    expect(() => checkEdits([{ beatFrame: 25, choice: 'mirror' }, { beatFrame: 25, choice: { drawSeed: 1 } }], beats, g, 66)).toThrow(/second edit at beat frame 25/);
    expect(() => checkEdits([{ beatFrame: 25, choice: { drawSeed: -1 } }], beats, g, 66)).toThrow(/drawSeed must be an integer/);
    expect(() => checkEdits([{ beatFrame: 25, choice: { pose: [1, 2] } }], beats, g, 66)).toThrow(/pose must be 66 integers/);
    expect(() => checkEdits([{ beatFrame: 25, choice: 'flip' }], beats, g, 66)).toThrow(/choice must be "mirror"/);
    expect(() => checkEdits('nope', beats, g, 66)).toThrow(/must be an array/);
  });

  test('the file form round-trips and refuses what is not an edits file', () => {
    const edits: DanceEdits = [{ window: 1, beatFrame: 80, choice: { drawSeed: 9 }, locked: true }];
    const parsed = parseEditsFile(writeEditsFile(7, 305, edits), 'e.json');
    expect(parsed).toEqual({ seed: 7, frameCount: 305, edits });
    expect(() => parseEditsFile('{', 'e.json')).toThrow(/e\.json: is not JSON/);
    expect(() => parseEditsFile('{"format":"x"}', 'e.json')).toThrow(/not a DanceAnyWay edits file/);
    expect(() => parseEditsFile('{"format":"danceanyway-edits","version":2}', 'e.json')).toThrow(/version 2/);
  });

  test('one edit per beat: a new choice replaces the old, removal leaves the rest', () => {
    const a = withEdit([], { window: 1, beatFrame: 80, choice: 'mirror', locked: false });
    const b = withEdit(a, { window: 0, beatFrame: 25, choice: { drawSeed: 1 }, locked: false });
    const c = withEdit(b, { window: 1, beatFrame: 80, choice: { drawSeed: 2 }, locked: true });
    expect(c.map((e) => e.beatFrame)).toEqual([25, 80]);
    expect(c[1].choice).toEqual({ drawSeed: 2 });
    expect(withoutEdit(c, 25)).toEqual([c[1]]);
  });

  test('alternative draws are fixed by seed, beat and slot, and differ between them', () => {
    const a = alternativeDrawSeeds(3, 2, 4);
    expect(alternativeDrawSeeds(3, 2, 4)).toEqual(a);
    expect(new Set([...a, ...alternativeDrawSeeds(3, 3, 4), ...alternativeDrawSeeds(4, 2, 4)]).size).toBe(12);
    expect(a.every((d) => Number.isInteger(d) && d >= 0 && d <= 0xffffffff)).toBe(true);
  });

  test('literal poses keep 1/32767 precision', () => {
    const p = somePose();
    const back = dequantizePose(quantizePose(p));
    for (let i = 0; i < p.length; i++) expect(Math.abs(back[i] - p[i])).toBeLessThanOrEqual(0.5 / 32767 + 1e-7);
  });
});

describe('mirrorPose', () => {
  test('swaps the sides, keeps the facing, and mirroring twice gives the pose back', () => {
    const p = somePose();
    const m = mirrorPose(p, skeleton);
    const map = mirrorBoneMap(skeleton);
    expect(map[boneOf('left_elbow')]).toBe(boneOf('right_elbow'));
    expect(map[boneOf('head_a')]).toBe(boneOf('head_b'));
    // The hip line (the facing's normal) points the same way, horizontally.
    const hipLine = (q: Float32Array): [number, number] => [q[boneOf('left_hip') * 3] - q[boneOf('right_hip') * 3], q[boneOf('left_hip') * 3 + 2] - q[boneOf('right_hip') * 3 + 2]];
    const [ax, az] = hipLine(p);
    const [bx, bz] = hipLine(m);
    expect((ax * bx + az * bz) / (Math.hypot(ax, az) * Math.hypot(bx, bz))).toBeCloseTo(1, 5);
    // Vertical components carry over to the partner bone; lengths stay 1.
    expect(m[boneOf('right_wrist') * 3 + 1]).toBeCloseTo(p[boneOf('left_wrist') * 3 + 1], 6);
    for (let b = 0; b < map.length; b++) expect(Math.hypot(m[b * 3], m[b * 3 + 1], m[b * 3 + 2])).toBeCloseTo(1, 5);
    const twice = mirrorPose(m, skeleton);
    for (let i = 0; i < p.length; i++) expect(twice[i]).toBeCloseTo(p[i], 5);
    expect(Math.max(...p.map((v, i) => Math.abs(v - m[i])))).toBeGreaterThan(0.1);
  });
});
