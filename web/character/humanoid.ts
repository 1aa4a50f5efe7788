// The humanoid bone set a character must have, and finding it in a loaded rig by name.
// Roles use VRM's humanoid names; Mixamo names (with or without a "mixamorig:" prefix)
// map onto them.
import type { Object3D } from 'three';

/** Bones the retargeter drives or reads, VRM humanoid names. */
export const REQUIRED_ROLES = [
  'hips', 'spine', 'neck', 'head',
  'leftUpperArm', 'leftLowerArm', 'leftHand', 'rightUpperArm', 'rightLowerArm', 'rightHand',
  'leftUpperLeg', 'leftLowerLeg', 'leftFoot', 'rightUpperLeg', 'rightLowerLeg', 'rightFoot',
] as const;

export const OPTIONAL_ROLES = [
  'chest', 'upperChest', 'leftShoulder', 'rightShoulder', 'leftToes', 'rightToes',
  'leftMiddleProximal', 'rightMiddleProximal', 'headTop',
] as const;

export type RequiredRole = (typeof REQUIRED_ROLES)[number];
export type OptionalRole = (typeof OPTIONAL_ROLES)[number];
export type HumanoidRole = RequiredRole | OptionalRole;

/** Mixamo bone name for each role (the default character uses these names too). */
export const MIXAMO_NAME: Readonly<Record<HumanoidRole, string>> = Object.freeze({
  hips: 'Hips', spine: 'Spine', chest: 'Spine1', upperChest: 'Spine2', neck: 'Neck', head: 'Head',
  headTop: 'HeadTop_End',
  leftShoulder: 'LeftShoulder', leftUpperArm: 'LeftArm', leftLowerArm: 'LeftForeArm', leftHand: 'LeftHand',
  leftMiddleProximal: 'LeftHandMiddle1',
  rightShoulder: 'RightShoulder', rightUpperArm: 'RightArm', rightLowerArm: 'RightForeArm', rightHand: 'RightHand',
  rightMiddleProximal: 'RightHandMiddle1',
  leftUpperLeg: 'LeftUpLeg', leftLowerLeg: 'LeftLeg', leftFoot: 'LeftFoot', leftToes: 'LeftToeBase',
  rightUpperLeg: 'RightUpLeg', rightLowerLeg: 'RightLeg', rightFoot: 'RightFoot', rightToes: 'RightToeBase',
});

/** The bones of one character, by role. */
export interface HumanoidRig {
  readonly bones: Readonly<Partial<Record<HumanoidRole, Object3D>>> & Readonly<Record<RequiredRole, Object3D>>;
}

export class MissingBonesError extends Error {
  readonly missing: readonly string[];
  constructor(missing: readonly string[], context: string) {
    super(
      `${context} lacks the humanoid bones ${missing.join(', ')}. ` +
        'Use a rig with Mixamo bone names (Hips, Spine, Neck, Head, LeftArm, LeftForeArm, LeftHand, ' +
        'LeftUpLeg, LeftLeg, LeftFoot and the Right ones; a "mixamorig:" prefix is fine) or a VRM humanoid.',
    );
    this.name = 'MissingBonesError';
    this.missing = missing;
  }
}

/** "mixamorig:LeftArm", "mixamorig1_LeftArm", "Armature|LeftArm" → "leftarm". */
function bareName(name: string): string {
  return name
    .replace(/^.*[:|]/, '')
    .replace(/^mixamorig\d*_?/i, '')
    .toLowerCase();
}

/** Finds Mixamo-named bones under `root` (three.js may have replaced ':' in names). */
export function findMixamoRig(root: Object3D, context = 'This model'): HumanoidRig {
  const byBareName = new Map<string, Object3D>();
  root.traverse((node) => {
    const key = bareName(node.name);
    if (!key) return;
    // The first match in traversal order wins, but a bone beats a mesh or group named alike.
    const seen = byBareName.get(key);
    if (!seen || (!isBone(seen) && isBone(node))) byBareName.set(key, node);
  });
  const bones: Partial<Record<HumanoidRole, Object3D>> = {};
  const missing: string[] = [];
  for (const role of [...REQUIRED_ROLES, ...OPTIONAL_ROLES]) {
    const found = byBareName.get(MIXAMO_NAME[role].toLowerCase());
    if (found) bones[role] = found;
    else if ((REQUIRED_ROLES as readonly string[]).includes(role)) missing.push(MIXAMO_NAME[role]);
  }
  if (missing.length > 0) throw new MissingBonesError(missing, context);
  return { bones: bones as HumanoidRig['bones'] };
}

function isBone(node: Object3D): boolean {
  return (node as Object3D & { isBone?: boolean }).isBone === true;
}
