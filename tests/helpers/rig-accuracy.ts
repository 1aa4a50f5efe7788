// Forward kinematics of a posed rig (world positions from three.js matrices) against the
// bone directions the motion asked for: the retargeting accuracy measure of the tests.
import { Vector3, type Object3D } from 'three';
import type { HumanoidRig, HumanoidRole } from '../../web/character/humanoid.ts';
import type { SkeletonDefinition } from '../../web/motion/types.ts';

/** Rig bone pair (from → to) and the motion points its direction must follow. */
const CHECKS: readonly [string, HumanoidRole, HumanoidRole, string, string][] = [
  ['hip line', 'rightUpperLeg', 'leftUpperLeg', 'right_hip', 'left_hip'],
  ['shoulder line', 'rightUpperArm', 'leftUpperArm', 'right_shoulder', 'left_shoulder'],
  ...(['left', 'right'] as const).flatMap((s): [string, HumanoidRole, HumanoidRole, string, string][] => [
    [`${s} upper arm`, `${s}UpperArm`, `${s}LowerArm`, `${s}_shoulder`, `${s}_elbow`],
    [`${s} forearm`, `${s}LowerArm`, `${s}Hand`, `${s}_elbow`, `${s}_wrist`],
    [`${s} hand`, `${s}Hand`, `${s}MiddleProximal`, `${s}_wrist`, `${s}_hand`],
    [`${s} thigh`, `${s}UpperLeg`, `${s}LowerLeg`, `${s}_hip`, `${s}_knee`],
    [`${s} shin`, `${s}LowerLeg`, `${s}Foot`, `${s}_knee`, `${s}_ankle`],
    [`${s} foot`, `${s}Foot`, `${s}Toes`, `${s}_ankle`, `${s}_toe`],
  ]),
];

export interface DirectionError {
  readonly name: string;
  readonly degrees: number;
}

const worldPosition = (o: Object3D) => o.getWorldPosition(new Vector3());

/** Angle between each rig bone's direction and the motion's, degrees. */
export function boneDirectionErrors(rig: HumanoidRig, skeleton: SkeletonDefinition, pose: Float32Array): DirectionError[] {
  const joint = (name: string) => {
    const j = skeleton.jointNames.indexOf(name);
    return new Vector3().fromArray(pose, j * 3);
  };
  const errors: DirectionError[] = [];
  const add = (name: string, rigDir: Vector3, motionDir: Vector3) =>
    errors.push({ name, degrees: (rigDir.angleTo(motionDir) * 180) / Math.PI });
  for (const [name, from, to, jFrom, jTo] of CHECKS) {
    const a = rig.bones[from];
    const b = rig.bones[to];
    if (!a || !b) continue;
    add(name, worldPosition(b).sub(worldPosition(a)), joint(jTo).sub(joint(jFrom)));
  }
  const neck = joint('left_shoulder').add(joint('right_shoulder')).multiplyScalar(0.5);
  const headDir = joint('head_a').add(joint('head_b')).multiplyScalar(0.5).sub(neck);
  add('neck', worldPosition(rig.bones.head).sub(worldPosition(rig.bones.neck)), headDir);
  if (rig.bones.headTop) add('head', worldPosition(rig.bones.headTop).sub(worldPosition(rig.bones.head)), headDir);
  return errors;
}

/** Normal of a three-point bend plane (upper × lower), unit. */
export function bendNormal(a: Vector3, m: Vector3, e: Vector3): Vector3 {
  return new Vector3().subVectors(m, a).cross(new Vector3().subVectors(e, m)).normalize();
}
