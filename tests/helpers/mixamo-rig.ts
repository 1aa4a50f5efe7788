// A synthetic Mixamo-named rig, shaped like an FBX→glTF conversion: an "Armature" node
// scaled by 0.01 and turned Z-up → Y-up, bones in centimetres, and every bone with its
// own arbitrary rest orientation (real rigs' bone axes follow no convention we rely on).
import { Bone, Group, Object3D, Quaternion, Vector3 } from 'three';
import { MIXAMO_NAME, type HumanoidRole } from '../../web/character/humanoid.ts';
import { seededRandom } from './dance-motion.ts';

export interface MixamoFixtureOptions {
  /** Prepended to every bone name, e.g. "mixamorig:" (default) or "". */
  prefix?: string;
  armatureScale?: number;
  /** Arms straight out ("T") or 45° down ("A"). */
  armPose?: 'T' | 'A';
  /** Seed of the bones' random rest orientations. */
  seed?: number;
  /** Roles to leave out (for the missing-bone error). */
  omit?: readonly HumanoidRole[];
}

type Layout = Partial<Record<HumanoidRole, [number, number, number]>>;
const PARENT: Partial<Record<HumanoidRole, HumanoidRole>> = {
  spine: 'hips', chest: 'spine', upperChest: 'chest', neck: 'upperChest', head: 'neck', headTop: 'head',
  leftShoulder: 'upperChest', leftUpperArm: 'leftShoulder', leftLowerArm: 'leftUpperArm', leftHand: 'leftLowerArm',
  leftMiddleProximal: 'leftHand', rightShoulder: 'upperChest', rightUpperArm: 'rightShoulder',
  rightLowerArm: 'rightUpperArm', rightHand: 'rightLowerArm', rightMiddleProximal: 'rightHand',
  leftUpperLeg: 'hips', leftLowerLeg: 'leftUpperLeg', leftFoot: 'leftLowerLeg', leftToes: 'leftFoot',
  rightUpperLeg: 'hips', rightLowerLeg: 'rightUpperLeg', rightFoot: 'rightLowerLeg', rightToes: 'rightFoot',
};

/** World rest positions, metres, Y up, facing +Z, left along +X (a 1.8 m figure). */
function layout(armPose: 'T' | 'A'): Layout {
  const arm = (d: number): [number, number, number] =>
    armPose === 'T' ? [0.18 + d, 1.45, 0] : [0.18 + d * Math.SQRT1_2, 1.45 - d * Math.SQRT1_2, 0];
  const left: Layout = {
    leftShoulder: [0.06, 1.45, 0.01], leftUpperArm: arm(0), leftLowerArm: arm(0.28), leftHand: arm(0.54),
    leftMiddleProximal: arm(0.64), leftUpperLeg: [0.1, 0.95, 0], leftLowerLeg: [0.1, 0.52, 0.01],
    leftFoot: [0.1, 0.09, -0.02], leftToes: [0.1, 0.015, 0.12],
  };
  const all: Layout = {
    hips: [0, 1.0, 0], spine: [0, 1.1, 0.01], chest: [0, 1.22, 0.01], upperChest: [0, 1.35, 0],
    neck: [0, 1.52, -0.01], head: [0, 1.62, 0.01], headTop: [0, 1.8, 0.01], ...left,
  };
  for (const [role, p] of Object.entries(left)) {
    all[role.replace('left', 'right') as HumanoidRole] = [-p[0], p[1], p[2]];
  }
  return all;
}

/** Builds the rig; `root` is what a glTF loader would return as the scene. */
export function buildMixamoFixture(options: MixamoFixtureOptions = {}): { root: Group; armature: Object3D; bones: Map<HumanoidRole, Bone> } {
  const prefix = options.prefix ?? 'mixamorig:';
  const random = seededRandom(options.seed ?? 1);
  const root = new Group();
  root.name = 'Scene';
  const armature = new Object3D();
  armature.name = 'Armature';
  armature.scale.setScalar(options.armatureScale ?? 0.01);
  armature.quaternion.setFromAxisAngle(new Vector3(1, 0, 0), -Math.PI / 2); // Z-up file, Y-up world
  root.add(armature);
  root.updateMatrixWorld(true);
  const bones = new Map<HumanoidRole, Bone>();
  const omit = new Set(options.omit ?? []);
  const worldRotation = new Quaternion();
  const parentWorld = new Quaternion();
  for (const [role, p] of Object.entries(layout(options.armPose ?? 'T')) as [HumanoidRole, [number, number, number]][]) {
    if (omit.has(role)) continue;
    const bone = new Bone();
    bone.name = prefix + MIXAMO_NAME[role];
    const parentRole = PARENT[role];
    const parent: Object3D = (parentRole && bones.get(parentRole)) || armature;
    parent.add(bone);
    bone.position.copy(parent.worldToLocal(new Vector3(...p)));
    worldRotation.setFromAxisAngle(new Vector3(random() - 0.5, random() - 0.5, random() - 0.5).normalize(), random() * Math.PI);
    bone.quaternion.copy(parent.getWorldQuaternion(parentWorld).invert().multiply(worldRotation));
    bone.updateMatrixWorld(true);
    bones.set(role, bone);
  }
  return { root, armature, bones };
}
