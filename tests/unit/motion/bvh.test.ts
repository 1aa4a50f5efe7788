import { describe, expect, test } from 'vitest';
import { ForwardKinematics, positionsToBones } from '../../../web/motion/fk.ts';
import { bvhFramePositions, parseBvh, writeBvh } from '../../../web/motion/bvh.ts';
import { toDanceJson } from '../../../web/motion/export-json.ts';
import type { DanceMotion, SkeletonDefinition } from '../../../web/motion/types.ts';
import { GaussianNoise } from '../../../web/generation/prng.ts';

const PARENTS = [2, 2, -1, 2, 3, 4, 5, 2, 7, 8, 9, 10, 2, 12, 13, 14, 2, 16, 17, 18, 19, 13, 4];
const NAMES = PARENTS.map((_, j) => `joint_${j}`);
const skeleton: SkeletonDefinition = {
  jointNames: NAMES,
  parents: PARENTS,
  boneChildren: PARENTS.flatMap((p, j) => (p >= 0 ? [j] : [])),
  boneLengthsMetres: Array.from({ length: 22 }, (_, b) => 0.05 + 0.02 * b),
};

/** Random but smooth bone directions (including near-reversals) and a wandering root. */
function randomMotion(frames: number): DanceMotion {
  const noise = new GaussianNoise(17);
  const B = 22;
  const bones = new Float32Array(frames * B * 3);
  const base = noise.fill(new Float32Array(B * 3));
  const speed = noise.fill(new Float32Array(B * 3));
  for (let f = 0; f < frames; f++) {
    for (let b = 0; b < B; b++) {
      const v = [0, 1, 2].map((a) => Math.sin(base[b * 3 + a] * 3 + 0.15 * f * speed[b * 3 + a]));
      const n = Math.hypot(...v);
      for (let a = 0; a < 3; a++) bones[(f * B + b) * 3 + a] = v[a] / n;
    }
  }
  const root = new Float32Array(frames * 3);
  for (let f = 0; f < frames; f++) root.set([0.3 * Math.sin(0.05 * f), 0.9 + 0.05 * Math.cos(0.3 * f), 0.01 * f], f * 3);
  const positions = new Float32Array(frames * PARENTS.length * 3);
  new ForwardKinematics(skeleton).apply(bones, root, frames, positions);
  return { skeleton, fps: 10, positions, frameCount: frames, complete: true, beatTimesSeconds: Float32Array.of(0.5, 1), durationSeconds: frames / 10 };
}

describe('forward kinematics', () => {
  test('bone vectors → positions → bone vectors round-trips and keeps bone lengths', () => {
    const motion = randomMotion(20);
    const bones = positionsToBones(skeleton, motion.positions, 20, new Float32Array(20 * 22 * 3));
    const again = new Float32Array(motion.positions.length);
    const root = new Float32Array(20 * 3);
    for (let f = 0; f < 20; f++) root.set(motion.positions.subarray((f * 23 + 2) * 3, (f * 23 + 2) * 3 + 3), f * 3);
    new ForwardKinematics(skeleton).apply(bones, root, 20, again);
    for (let i = 0; i < again.length; i++) expect(Math.abs(again[i] - motion.positions[i])).toBeLessThan(1e-5);
  });

  test('refuses a parent list that is not a tree', () => {
    const cyclic = { ...skeleton, parents: PARENTS.map((p, j) => (j === 3 ? 4 : p)) };
    expect(() => new ForwardKinematics(cyclic)).toThrow(/not a tree/);
  });
});

describe('BVH', () => {
  test('FK of the written BVH reproduces every joint position of every frame', () => {
    const motion = randomMotion(120);
    const text = writeBvh(motion);
    const clip = parseBvh(text);
    expect(clip.frames).toHaveLength(120);
    expect(clip.frameTimeSeconds).toBeCloseTo(0.1, 6);
    // The root plus one BVH joint per bone, named after the joint the bone ends at.
    expect(clip.joints.map((j) => j.name).sort()).toEqual([...NAMES].sort());
    let worst = 0;
    for (let f = 0; f < 120; f++) {
      const world = bvhFramePositions(clip, f);
      clip.joints.forEach((joint, k) => {
        const j = NAMES.indexOf(joint.name);
        // Root: its position; a bone joint: the end of its segment is its skeleton joint.
        const got = j === 2 ? world[k].position : world[k].tail;
        for (let a = 0; a < 3; a++) worst = Math.max(worst, Math.abs(got[a] - motion.positions[(f * 23 + j) * 3 + a]));
      });
    }
    expect(worst).toBeLessThan(1e-4);
  });

  test('rest offsets are the bone lengths and the channel layout is standard', () => {
    const text = writeBvh(randomMotion(3));
    expect(text.startsWith('HIERARCHY\nROOT joint_2\n{\n  OFFSET 0.000000 0.000000 0.000000\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n')).toBe(true);
    const clip = parseBvh(text);
    for (const joint of clip.joints) {
      const child = clip.joints.find((k) => clip.joints[k.parent] === joint);
      const segment = child ? child.offset : joint.endSite;
      if (joint.parent < 0 || !segment) continue;
      const b = skeleton.boneChildren.indexOf(NAMES.indexOf(joint.name));
      expect(Math.hypot(...segment)).toBeCloseTo(skeleton.boneLengthsMetres[b], 5);
    }
    expect(() => parseBvh('HIERARCHY\nROOT x {')).toThrow(/BVH: /);
  });
});

describe('JSON export', () => {
  test('has fps, joints, parents, positions (frames × joints × xyz) and beats', () => {
    const motion = randomMotion(12);
    const json = toDanceJson(motion);
    expect(json.fps).toBe(10);
    expect(json.joints).toEqual(NAMES);
    expect(json.parents).toEqual(PARENTS);
    expect(json.beats).toEqual([0.5, 1]);
    expect(json.positions).toHaveLength(12);
    expect(json.positions[5]).toHaveLength(23);
    expect(json.positions[5][7][1]).toBeCloseTo(motion.positions[(5 * 23 + 7) * 3 + 1], 4);
  });
});
