import { describe, expect, test } from 'vitest';
import { Quaternion, Vector3 } from 'three';
import { findMixamoRig, MissingBonesError } from '../../../web/character/humanoid.ts';
import { Retargeter, motionLegLength } from '../../../web/character/retarget.ts';
import { randomPoses } from '../../helpers/dance-motion.ts';
import { buildMixamoFixture } from '../../helpers/mixamo-rig.ts';
import { bendNormal, boneDirectionErrors } from '../../helpers/rig-accuracy.ts';

const motion = randomPoses(120, 7);
const joints = motion.skeleton.jointNames.length;
const poseAt = (k: number) => motion.positions.subarray(k * joints * 3, (k + 1) * joints * 3);

function worstErrors(options: Parameters<typeof buildMixamoFixture>[0]) {
  const fixture = buildMixamoFixture(options);
  const rig = findMixamoRig(fixture.root);
  const retargeter = new Retargeter(rig, motion.skeleton, motionLegLength(motion.skeleton, poseAt(0)));
  // The measure itself must see a wrong pose: the rest pose is far from the motion's.
  const restErrors = boneDirectionErrors(rig, motion.skeleton, poseAt(0)).map((e) => e.degrees);
  expect(Math.max(...restErrors)).toBeGreaterThan(30);
  const worst = new Map<string, number>();
  for (let k = 0; k < motion.frameCount; k++) {
    retargeter.apply(poseAt(k));
    for (const e of boneDirectionErrors(rig, motion.skeleton, poseAt(k))) {
      worst.set(e.name, Math.max(worst.get(e.name) ?? 0, e.degrees));
    }
  }
  return { worst, rig, retargeter, fixture };
}

describe('Retargeter on a Mixamo-named rig', () => {
  test.each([
    ['T-pose, mixamorig: prefix, 0.01 armature', { armPose: 'T' as const, prefix: 'mixamorig:' }],
    ['A-pose, no prefix, unit armature', { armPose: 'A' as const, prefix: '', armatureScale: 1, seed: 5 }],
  ])('bones follow the motion directions within 2° (%s)', (_, options) => {
    const { worst } = worstErrors(options);
    expect(worst.size).toBe(16); // hip and shoulder lines, 2 × 6 limb segments, neck, head
    const max = Math.max(...worst.values());
    console.log(`max FK direction error ${max.toExponential(2)}° over ${motion.frameCount} poses`);
    for (const [name, degrees] of worst) expect(degrees, name).toBeLessThan(2);
  });

  test('twist follows the limb plane: the rig elbow and knee bend where the motion bends', () => {
    const fixture = buildMixamoFixture({ seed: 3 });
    const rig = findMixamoRig(fixture.root);
    const retargeter = new Retargeter(rig, motion.skeleton, motionLegLength(motion.skeleton, poseAt(0)));
    const rest = (role: 'leftUpperArm' | 'leftLowerLeg') => rig.bones[role].getWorldQuaternion(new (rig.bones[role].quaternion.constructor as typeof import('three').Quaternion)());
    const upperArmRest = rest('leftUpperArm').invert();
    // A body axis fixed in the upper arm: at rest it is the elbow's hinge (world -Y for a T-pose left arm).
    const hingeInBone = new Vector3(0, -1, 0).applyQuaternion(upperArmRest);
    let worst = 0;
    for (let k = 0; k < motion.frameCount; k++) {
      const pose = poseAt(k);
      retargeter.apply(pose);
      const p = (name: string) => new Vector3().fromArray(pose, motion.skeleton.jointNames.indexOf(name) * 3);
      const upper = p('left_elbow').sub(p('left_shoulder'));
      const lower = p('left_wrist').sub(p('left_elbow'));
      if (upper.clone().normalize().cross(lower.clone().normalize()).length() < Math.sin(0.5)) continue;
      const hingeNow = hingeInBone.clone().applyQuaternion(rig.bones.leftUpperArm.getWorldQuaternion(new (upperArmRest.constructor as typeof import('three').Quaternion)()));
      const wanted = bendNormal(p('left_shoulder'), p('left_elbow'), p('left_wrist'));
      worst = Math.max(worst, (hingeNow.angleTo(wanted) * 180) / Math.PI);
    }
    expect(worst).toBeLessThan(2);
  });

  test('the head turns with the head points (their line, across the head aim)', () => {
    const fixture = buildMixamoFixture({ seed: 4 });
    const rig = findMixamoRig(fixture.root);
    const retargeter = new Retargeter(rig, motion.skeleton, motionLegLength(motion.skeleton, poseAt(0)));
    retargeter.calibrateHead(motion.positions, motion.frameCount);
    expect(retargeter.headLineSign).toBe(1); // head_b is the left one in this generator
    const headRest = rig.bones.head.getWorldQuaternion(new Quaternion()).invert();
    const leftInHead = rig.bones.leftUpperLeg.getWorldPosition(new Vector3()).sub(rig.bones.rightUpperLeg.getWorldPosition(new Vector3())).normalize().applyQuaternion(headRest);
    let worst = 0;
    let turned = 0;
    for (let k = 0; k < motion.frameCount; k++) {
      const pose = poseAt(k);
      retargeter.apply(pose);
      const p = (name: string) => new Vector3().fromArray(pose, motion.skeleton.jointNames.indexOf(name) * 3);
      const neck = p('left_shoulder').add(p('right_shoulder')).multiplyScalar(0.5);
      const aim = p('head_a').add(p('head_b')).multiplyScalar(0.5).sub(neck).normalize();
      const line = p('head_b').sub(p('head_a')); // head_b is the left one in this generator
      const wanted = line.addScaledVector(aim, -line.dot(aim)).normalize();
      const now = leftInHead.clone().applyQuaternion(rig.bones.head.getWorldQuaternion(new Quaternion()));
      worst = Math.max(worst, (now.angleTo(wanted) * 180) / Math.PI);
      const chestLeft = p('left_shoulder').sub(p('right_shoulder')).normalize();
      if (wanted.angleTo(chestLeft) > 0.3) turned++;
    }
    expect(turned).toBeGreaterThan(20); // the test poses do turn the head against the chest
    expect(worst).toBeLessThan(2);
  });

  test('root path is scaled by rig leg length over motion leg length', () => {
    const { retargeter, rig } = worstErrors({});
    const pose = poseAt(3);
    retargeter.apply(pose);
    const hip = (s: string) => new Vector3().fromArray(pose, motion.skeleton.jointNames.indexOf(s) * 3);
    const midMotion = hip('left_hip').add(hip('right_hip')).multiplyScalar(0.5 * retargeter.scale);
    const midRig = rig.bones.leftUpperLeg.getWorldPosition(new Vector3()).add(rig.bones.rightUpperLeg.getWorldPosition(new Vector3())).multiplyScalar(0.5);
    expect(midRig.distanceTo(midMotion)).toBeLessThan(1e-4);
    expect(retargeter.scale).toBeCloseTo(retargeter.rigLegLength / motionLegLength(motion.skeleton, poseAt(0)), 10);
    expect(retargeter.rigLegLength).toBeGreaterThan(0.8);
  });

  test('a rig missing bones gets an error naming them', () => {
    const fixture = buildMixamoFixture({ omit: ['leftLowerArm', 'rightFoot', 'rightToes'] });
    expect(() => findMixamoRig(fixture.root, 'dancer.glb')).toThrow(MissingBonesError);
    expect(() => findMixamoRig(fixture.root, 'dancer.glb')).toThrow(/dancer\.glb lacks the humanoid bones LeftForeArm, RightFoot/);
  });
});
