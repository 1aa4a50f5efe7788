import { describe, expect, test } from 'vitest';
import { Box3, Quaternion, SkinnedMesh, Vector3 } from 'three';
import { CharacterAnimator } from '../../../web/character/animator.ts';
import { createDefaultCharacter, proportionsFromSkeleton } from '../../../web/character/default-character.ts';
import { Retargeter, motionLegLength } from '../../../web/character/retarget.ts';
import { canonicalSkeleton, proceduralDance, randomPoses } from '../../helpers/dance-motion.ts';
import { boneDirectionErrors } from '../../helpers/rig-accuracy.ts';

const skeleton = canonicalSkeleton();

function bodyMesh(object: import('three').Object3D): SkinnedMesh {
  let found: SkinnedMesh | null = null;
  object.traverse((o) => { if ((o as SkinnedMesh).isSkinnedMesh) found = o as SkinnedMesh; });
  if (!found) throw new Error('no skinned mesh');
  return found;
}

describe('default character', () => {
  test('is a skinned humanoid sized from the motion skeleton, weights normalized', () => {
    const character = createDefaultCharacter(skeleton);
    const mesh = bodyMesh(character.object);
    expect(mesh.skeleton.bones.map((b) => b.name)).toEqual(expect.arrayContaining(['Hips', 'Spine', 'Spine1', 'Spine2', 'Neck', 'Head', 'LeftArm', 'LeftForeArm', 'LeftHand', 'RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase']));
    const weights = mesh.geometry.getAttribute('skinWeight');
    const indices = mesh.geometry.getAttribute('skinIndex');
    let blended = 0;
    for (let i = 0; i < weights.count; i++) {
      const sum = weights.getX(i) + weights.getY(i) + weights.getZ(i) + weights.getW(i);
      expect(sum).toBeCloseTo(1, 5);
      expect(indices.getX(i)).toBeLessThan(mesh.skeleton.bones.length);
      if (weights.getX(i) < 0.95) blended++;
    }
    // Joints deform smoothly: a good share of the vertices blend two bones.
    expect(blended / weights.count).toBeGreaterThan(0.15);
    const size = new Box3().setFromBufferAttribute(mesh.geometry.getAttribute('position') as import('three').BufferAttribute).getSize(new Vector3());
    expect(size.y).toBeGreaterThan(1.55);
    expect(size.y).toBeLessThan(1.9);
    const p = proportionsFromSkeleton(skeleton);
    const lengths = skeleton.boneLengthsMetres;
    expect(p.upperLeg).toBeCloseTo(lengths[skeleton.boneChildren.indexOf(skeleton.jointNames.indexOf('left_knee'))], 6);
    character.dispose();
  });

  test('retargeted bones follow the motion directions within 2°', () => {
    const motion = randomPoses(100, 11);
    const character = createDefaultCharacter(motion.skeleton);
    const joints = motion.skeleton.jointNames.length;
    const pose = (k: number) => motion.positions.subarray(k * joints * 3, (k + 1) * joints * 3);
    const retargeter = new Retargeter(character.rig, motion.skeleton, motionLegLength(motion.skeleton, pose(0)));
    expect(retargeter.scale).toBeGreaterThan(0.97);
    expect(retargeter.scale).toBeLessThan(1.03);
    let worst = 0;
    let checks = 0;
    for (let k = 0; k < motion.frameCount; k++) {
      retargeter.apply(pose(k));
      for (const e of boneDirectionErrors(character.rig, motion.skeleton, pose(k))) {
        worst = Math.max(worst, e.degrees);
        checks++;
      }
    }
    console.log(`default character: max FK direction error ${worst.toExponential(2)}° over ${checks} bone checks`);
    expect(checks).toBe(100 * 16);
    expect(worst).toBeLessThan(2);
  });

  test('dances on the floor: lowest foot bone near the floor through a procedural dance', () => {
    const motion = proceduralDance({ frames: 30 });
    const character = createDefaultCharacter(motion.skeleton);
    const joints = motion.skeleton.jointNames.length;
    const pose = (k: number) => motion.positions.subarray(k * joints * 3, (k + 1) * joints * 3);
    const retargeter = new Retargeter(character.rig, motion.skeleton, motionLegLength(motion.skeleton, pose(0)));
    for (let k = 0; k < motion.frameCount; k++) {
      retargeter.apply(pose(k));
      const toes = ['leftToes', 'rightToes'] as const;
      const lowest = Math.min(...toes.map((r) => character.rig.bones[r]!.getWorldPosition(new Vector3()).y));
      expect(lowest).toBeGreaterThan(-0.03);
      expect(lowest).toBeLessThan(0.08);
    }
  });
});

describe('smooth display', () => {
  test('bones turn smoothly at 60 fps: rotation beyond the change of direction (twist) stays small', () => {
    const motion = proceduralDance({ frames: 80, tempoBpm: 128 });
    const character = createDefaultCharacter(motion.skeleton);
    const animator = new CharacterAnimator(character, motion);
    const b = character.rig.bones;
    // Each limb bone and the bone it points at.
    const pairs = [
      [b.leftUpperArm, b.leftLowerArm], [b.leftLowerArm, b.leftHand], [b.rightUpperArm, b.rightLowerArm], [b.rightLowerArm, b.rightHand],
      [b.leftUpperLeg, b.leftLowerLeg], [b.leftLowerLeg, b.leftFoot], [b.rightUpperLeg, b.rightLowerLeg], [b.rightLowerLeg, b.rightFoot],
      [b.neck, b.head],
    ] as const;
    const previous = pairs.map(() => ({ q: new Quaternion(), dir: new Vector3() }));
    let worstTwist = 0;
    let worstTurn = 0;
    for (let i = 0; i < 7 * 60; i++) {
      animator.update(0.2 + i / 60);
      pairs.forEach(([bone, child], k) => {
        const q = bone.getWorldQuaternion(new Quaternion());
        const dir = child.getWorldPosition(new Vector3()).sub(bone.getWorldPosition(new Vector3())).normalize();
        if (i > 0) {
          const turn = (q.angleTo(previous[k].q) * 180) / Math.PI;
          const swing = (dir.angleTo(previous[k].dir) * 180) / Math.PI;
          worstTurn = Math.max(worstTurn, turn);
          worstTwist = Math.max(worstTwist, turn - swing);
        }
        previous[k].q.copy(q);
        previous[k].dir.copy(dir);
      });
    }
    console.log(`largest per-frame bone turn ${worstTurn.toFixed(2)}°, of which beyond its change of direction ${worstTwist.toFixed(2)}°`);
    // The limb planes themselves turn here (about 6.5° a frame at the fastest swing); a twist
    // flip (180° about the bone over a few frames as a limb straightens) would be far more.
    expect(worstTwist).toBeLessThan(12);
    expect(worstTurn).toBeLessThan(25);
  });
});
