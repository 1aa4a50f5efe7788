import { describe, expect, test } from 'vitest';
import { Vector3 } from 'three';
import { CharacterAnimator } from '../../../web/character/animator.ts';
import { createDefaultCharacter } from '../../../web/character/default-character.ts';
import { FootContacts, solveLegIk } from '../../../web/character/foot-lock.ts';
import { proceduralDance } from '../../helpers/dance-motion.ts';
import { buildMixamoFixture } from '../../helpers/mixamo-rig.ts';
import { findMixamoRig } from '../../../web/character/humanoid.ts';

// The whole body drifts 0.1 m/s while the feet stay low and slow: a sliding dancer.
const motion = proceduralDance({ frames: 60, travelMetresPerSecond: [0.1, 0] });

function footTrack(footLock: boolean, from: number, to: number): { drift: number; motionDrift: number } {
  const character = createDefaultCharacter(motion.skeleton);
  const animator = new CharacterAnimator(character, motion, { footLock });
  const foot = character.rig.bones.leftFoot;
  const start = new Vector3();
  let drift = 0;
  for (let t = from; t <= to + 1e-9; t += 1 / 60) {
    animator.update(t);
    const p = foot.getWorldPosition(new Vector3());
    if (t === from) start.copy(p);
    drift = Math.max(drift, Math.hypot(p.x - start.x, p.z - start.z));
  }
  return { drift, motionDrift: 0.1 * (to - from) };
}

describe('foot contact and lock', () => {
  test('detects contact on low, slow feet and not on a lifted foot', () => {
    const contacts = new FootContacts(motion, 0);
    contacts.refresh(motion);
    expect(contacts.weight(0, 1.0, motion.fps)).toBe(1);
    const lifted = { ...motion, positions: motion.positions.slice() };
    const joints = motion.skeleton.jointNames.length;
    for (let k = 0; k < motion.frameCount; k++) {
      for (const name of ['left_ankle', 'left_heel', 'left_toe']) lifted.positions[(k * joints + motion.skeleton.jointNames.indexOf(name)) * 3 + 1] += 0.3;
    }
    const liftedContacts = new FootContacts(lifted, 0);
    liftedContacts.refresh(lifted);
    expect(liftedContacts.weight(0, 1.0, motion.fps)).toBe(0);
    expect(liftedContacts.weight(1, 1.0, motion.fps)).toBe(1);
  });

  test('a planted foot does not slide with the lock, and slides without it', () => {
    const locked = footTrack(true, 1.0, 1.6);
    const free = footTrack(false, 1.0, 1.6);
    expect(free.drift).toBeGreaterThan(0.04);
    expect(locked.drift).toBeLessThan(0.005);
  });

  test('ankles stay above the floor when a few frames dip below it', () => {
    const dipped = { ...motion, positions: motion.positions.slice() };
    const stride = motion.skeleton.jointNames.length * 3;
    for (const k of [20, 21]) for (let j = 1; j < stride; j += 3) dipped.positions[k * stride + j] -= 0.1;
    const lowestAnkle = (footLock: boolean) => {
      const character = createDefaultCharacter(motion.skeleton);
      const restAnkle = character.rig.bones.leftFoot.getWorldPosition(new Vector3()).y;
      const animator = new CharacterAnimator(character, dipped, { footLock });
      let lowest = Infinity;
      for (let t = 1.8; t <= 2.4; t += 1 / 60) {
        animator.update(t);
        for (const foot of [character.rig.bones.leftFoot, character.rig.bones.rightFoot]) lowest = Math.min(lowest, foot.getWorldPosition(new Vector3()).y);
      }
      return lowest - restAnkle;
    };
    expect(lowestAnkle(false)).toBeLessThan(-0.05);
    expect(lowestAnkle(true)).toBeGreaterThan(-0.001);
  });

  test('two-bone IK reaches a reachable ankle target on a scaled armature', () => {
    const fixture = buildMixamoFixture({ seed: 9 });
    const rig = findMixamoRig(fixture.root);
    const { leftUpperLeg, leftLowerLeg, leftFoot } = rig.bones;
    const goal = leftUpperLeg.getWorldPosition(new Vector3()).add(new Vector3(0.1, -0.7, 0.25));
    const footRotation = leftFoot.getWorldQuaternion(new (leftFoot.quaternion.constructor as typeof import('three').Quaternion)());
    solveLegIk(leftUpperLeg, leftLowerLeg, leftFoot, goal);
    expect(leftFoot.getWorldPosition(new Vector3()).distanceTo(goal)).toBeLessThan(1e-4);
    expect(leftFoot.getWorldQuaternion(footRotation.clone()).angleTo(footRotation)).toBeLessThan(1e-4);
  });
});
