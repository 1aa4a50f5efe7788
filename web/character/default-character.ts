// The project's own character, built in code: a shaded, skinned mannequin with Mixamo
// bone names, sized from the motion skeleton's bone lengths. No third-party assets.
import { Bone, Color, Group, MeshStandardMaterial, Skeleton, SkinnedMesh, Vector3 } from 'three';
import type { SkeletonDefinition } from '../motion/types.ts';
import { buildBodyGeometry, capsuleProfile, ellipsoidProfile, partFrame, type BodyPart, type ProfileRing, type Weights } from './body-geometry.ts';
import type { Character } from './character.ts';
import { disposeObjectTree } from './character.ts';
import { findMixamoRig, MIXAMO_NAME } from './humanoid.ts';

/** Body measures, metres. */
export interface BodyProportions {
  upperLeg: number;
  lowerLeg: number;
  ankleHeight: number;
  hipHalfWidth: number;
  /** Waist (the motion's spine joint) above the hip line. */
  waistAboveHips: number;
  /** Shoulder line above the waist. */
  shouldersAboveWaist: number;
  shoulderHalfWidth: number;
  upperArm: number;
  forearm: number;
  hand: number;
  /** Mid-shoulders to the head's centre. */
  neckToHead: number;
}

export const DEFAULT_PROPORTIONS: Readonly<BodyProportions> = Object.freeze({
  upperLeg: 0.45, lowerLeg: 0.42, ankleHeight: 0.08, hipHalfWidth: 0.09, waistAboveHips: 0.12,
  shouldersAboveWaist: 0.29, shoulderHalfWidth: 0.17, upperArm: 0.28, forearm: 0.25, hand: 0.08, neckToHead: 0.23,
});

/**
 * Proportions from the skeleton's bone lengths where the tree has that bone (by joint
 * names). Widths are not bone lengths: they come from `referencePose` (one frame,
 * joints × 3) when given, kept within human limits, else from the defaults.
 */
export function proportionsFromSkeleton(skeleton: SkeletonDefinition, referencePose?: Float32Array): BodyProportions {
  const p: BodyProportions = { ...DEFAULT_PROPORTIONS };
  if (referencePose) {
    const halfWidth = (a: string, b: string, lo: number, hi: number, fallback: number) => {
      const i = skeleton.jointNames.indexOf(a) * 3;
      const j = skeleton.jointNames.indexOf(b) * 3;
      if (i < 0 || j < 0) return fallback;
      const d = Math.hypot(referencePose[i] - referencePose[j], referencePose[i + 1] - referencePose[j + 1], referencePose[i + 2] - referencePose[j + 2]) / 2;
      return Number.isFinite(d) ? Math.min(Math.max(d, lo), hi) : fallback;
    };
    p.hipHalfWidth = halfWidth('left_hip', 'right_hip', 0.07, 0.14, p.hipHalfWidth);
    p.shoulderHalfWidth = halfWidth('left_shoulder', 'right_shoulder', 0.14, 0.24, p.shoulderHalfWidth);
  }
  const length = (parent: string, child: string): number | null => {
    const lengths = (['left', 'right'] as const).map((side) => {
      const c = skeleton.jointNames.indexOf(`${side}_${child}`.replace(/^(left|right)_spine$/, 'spine'));
      const pa = skeleton.jointNames.indexOf(`${side}_${parent}`.replace(/^(left|right)_spine$/, 'spine'));
      const bone = skeleton.boneChildren.indexOf(c);
      return c >= 0 && bone >= 0 && skeleton.parents[c] === pa ? skeleton.boneLengthsMetres[bone] : NaN;
    });
    const mean = (lengths[0] + lengths[1]) / 2;
    return Number.isFinite(mean) && mean > 0 ? mean : null;
  };
  p.upperLeg = length('hip', 'knee') ?? p.upperLeg;
  p.lowerLeg = length('knee', 'ankle') ?? p.lowerLeg;
  p.upperArm = length('shoulder', 'elbow') ?? p.upperArm;
  p.forearm = length('elbow', 'wrist') ?? p.forearm;
  p.hand = length('wrist', 'hand') ?? p.hand;
  const vertical = (diagonal: number | null, halfWidth: number) =>
    diagonal !== null && diagonal > halfWidth ? Math.sqrt(diagonal * diagonal - halfWidth * halfWidth) : null;
  p.waistAboveHips = vertical(length('spine', 'hip'), p.hipHalfWidth) ?? p.waistAboveHips;
  p.shouldersAboveWaist = vertical(length('spine', 'shoulder'), p.shoulderHalfWidth) ?? p.shouldersAboveWaist;
  return p;
}

export interface DefaultCharacterOptions {
  proportions?: Partial<BodyProportions>;
  /** One frame of the motion (joints × 3, metres), for the hip and shoulder widths. */
  referencePose?: Float32Array;
  shirt?: Color;
  trousers?: Color;
}

const BONES = [
  'hips', 'spine', 'chest', 'upperChest', 'neck', 'head', 'headTop',
  'leftShoulder', 'leftUpperArm', 'leftLowerArm', 'leftHand', 'leftMiddleProximal',
  'rightShoulder', 'rightUpperArm', 'rightLowerArm', 'rightHand', 'rightMiddleProximal',
  'leftUpperLeg', 'leftLowerLeg', 'leftFoot', 'leftToes', 'rightUpperLeg', 'rightLowerLeg', 'rightFoot', 'rightToes',
] as const;
type BoneRole = (typeof BONES)[number];
const PARENT: Partial<Record<BoneRole, BoneRole>> = {
  spine: 'hips', chest: 'spine', upperChest: 'chest', neck: 'upperChest', head: 'neck', headTop: 'head',
  leftShoulder: 'upperChest', leftUpperArm: 'leftShoulder', leftLowerArm: 'leftUpperArm', leftHand: 'leftLowerArm', leftMiddleProximal: 'leftHand',
  rightShoulder: 'upperChest', rightUpperArm: 'rightShoulder', rightLowerArm: 'rightUpperArm', rightHand: 'rightLowerArm', rightMiddleProximal: 'rightHand',
  leftUpperLeg: 'hips', leftLowerLeg: 'leftUpperLeg', leftFoot: 'leftLowerLeg', leftToes: 'leftFoot',
  rightUpperLeg: 'hips', rightLowerLeg: 'rightUpperLeg', rightFoot: 'rightLowerLeg', rightToes: 'rightFoot',
};
const bone = (role: BoneRole) => BONES.indexOf(role);

/** Weights blending bone a into bone b as `x` goes from `from` to `to`. */
function blend(a: BoneRole, b: BoneRole, x: number, from: number, to: number): Weights {
  const t = Math.min(Math.max((x - from) / (to - from), 0), 1);
  const s = t * t * (3 - 2 * t);
  return [[bone(a), 1 - s], [bone(b), s]];
}

/** Rest (T-pose) bone positions, world metres, facing +Z, the character's left along +X. */
function restLayout(p: BodyProportions): Record<BoneRole, Vector3> {
  const ankleY = p.ankleHeight;
  const kneeY = ankleY + p.lowerLeg;
  const hipY = kneeY + p.upperLeg;
  const shoulderY = hipY + p.waistAboveHips + p.shouldersAboveWaist;
  const spineY = (t: number) => hipY + 0.1 + (shoulderY - 0.08 - hipY - 0.1) * t;
  const headY = shoulderY + p.neckToHead - 0.1;
  const L: Partial<Record<BoneRole, Vector3>> = {
    hips: new Vector3(0, hipY + 0.03, 0), spine: new Vector3(0, spineY(0), 0), chest: new Vector3(0, spineY(0.5), 0.005),
    upperChest: new Vector3(0, spineY(1), 0), neck: new Vector3(0, shoulderY + 0.03, -0.01), head: new Vector3(0, headY, 0),
    headTop: new Vector3(0, headY + 0.23, 0),
  };
  for (const [side, sx] of [['left', 1], ['right', -1]] as const) {
    const w = p.shoulderHalfWidth;
    L[`${side}Shoulder`] = new Vector3(sx * 0.04, shoulderY - 0.01, 0);
    L[`${side}UpperArm`] = new Vector3(sx * w, shoulderY, 0);
    L[`${side}LowerArm`] = new Vector3(sx * (w + p.upperArm), shoulderY, 0);
    L[`${side}Hand`] = new Vector3(sx * (w + p.upperArm + p.forearm), shoulderY, 0);
    L[`${side}MiddleProximal`] = new Vector3(sx * (w + p.upperArm + p.forearm + p.hand + 0.02), shoulderY, 0);
    L[`${side}UpperLeg`] = new Vector3(sx * p.hipHalfWidth, hipY, 0);
    L[`${side}LowerLeg`] = new Vector3(sx * p.hipHalfWidth, kneeY, 0);
    L[`${side}Foot`] = new Vector3(sx * p.hipHalfWidth, ankleY, 0);
    L[`${side}Toes`] = new Vector3(sx * p.hipHalfWidth, 0.025, 0.13);
  }
  return L as Record<BoneRole, Vector3>;
}

const X = new Vector3(1, 0, 0);
const Y = new Vector3(0, 1, 0);
const Z = new Vector3(0, 0, 1);

function bodyParts(L: Record<BoneRole, Vector3>, p: BodyProportions, shirt: Color, trousers: Color): BodyPart[] {
  const skin = new Color(0xd9a47e);
  const shoe = new Color(0x2b2d33);
  const hair = new Color(0x3a2719);
  const dark = new Color(0x1b1b22);
  const hipY = L.leftUpperLeg.y;
  const shoulderY = L.leftUpperArm.y;
  const parts: BodyPart[] = [];
  const ease = (x: number) => x * x * (3 - 2 * x);
  const lerpRings = (keys: readonly [number, number, number][], rings: number): ProfileRing[] => {
    // keys: (x, ru, rv); rounded caps at both ends.
    const out: ProfileRing[] = [];
    const first = keys[0];
    const last = keys[keys.length - 1];
    for (let i = 0; i < 5; i++) {
      const th = (i / 5) * (Math.PI / 2);
      out.push({ x: first[0] - Math.cos(th) * first[1] * 0.6, ru: Math.sin(th) * first[1], rv: Math.sin(th) * first[2] });
    }
    for (let i = 0; i <= rings; i++) {
      const x = first[0] + ((last[0] - first[0]) * i) / rings;
      let k = 0;
      while (k < keys.length - 2 && keys[k + 1][0] < x) k++;
      const t = ease(Math.min(Math.max((x - keys[k][0]) / (keys[k + 1][0] - keys[k][0]), 0), 1));
      out.push({ x, ru: keys[k][1] + (keys[k + 1][1] - keys[k][1]) * t, rv: keys[k][2] + (keys[k + 1][2] - keys[k][2]) * t });
    }
    for (let i = 4; i >= 0; i--) {
      const th = (i / 5) * (Math.PI / 2);
      out.push({ x: last[0] + Math.cos(th) * last[1] * 0.6, ru: Math.sin(th) * last[1], rv: Math.sin(th) * last[2] });
    }
    return out;
  };

  // Torso, pelvis to shoulders: weights follow the spine bones by height.
  const torsoBottom = hipY - 0.1;
  const spineBones: BoneRole[] = ['hips', 'spine', 'chest', 'upperChest'];
  const waist = hipY + p.waistAboveHips - torsoBottom;
  const top = shoulderY + 0.03 - torsoBottom;
  parts.push({
    origin: new Vector3(0, torsoBottom, 0), ...partFrame(Y, X),
    profile: lerpRings([[0.035, 0.16, 0.1], [0.1, 0.178, 0.115], [0.17, 0.165, 0.11], [waist, 0.13, 0.1], [top * 0.75, 0.165, 0.115], [top - 0.06, 0.18, 0.1], [top, 0.14, 0.085]], 22),
    weights: (_x, pos) => {
      const heights = spineBones.map((r) => L[r].y);
      let w: Weights = [[bone('upperChest'), 1]];
      for (let i = 0; i < heights.length - 1; i++) {
        if (pos.y < heights[i + 1]) { w = blend(spineBones[i], spineBones[i + 1], pos.y, heights[i], heights[i + 1]); break; }
      }
      if (pos.y < hipY + 0.02 && Math.abs(pos.x) > 0.04) {
        // Lower pelvis moves a little with the thighs, so the crotch does not tear.
        const leg: BoneRole = pos.x > 0 ? 'leftUpperLeg' : 'rightUpperLeg';
        const s = Math.min((hipY + 0.02 - pos.y) / 0.12, 1) * 0.5;
        return [[bone('hips'), 1 - s], [bone(leg), s]];
      }
      if (pos.y > shoulderY - 0.1 && Math.abs(pos.x) > 0.08) {
        const side = pos.x > 0 ? 'left' : 'right';
        const s = Math.min((Math.abs(pos.x) - 0.08) / 0.1, 1) * Math.min((pos.y - shoulderY + 0.1) / 0.08, 1);
        return [...w.map(([b, v]) => [b, v * (1 - s)] as const), [bone(`${side}Shoulder`), s * 0.6], [bone(`${side}UpperArm`), s * 0.4]];
      }
      return w;
    },
    color: (_x, pos) => (pos.y < hipY + 0.07 ? trousers : shirt), // belt line above the hip joints
  });
  // Neck and head.
  const neckBottom = shoulderY - 0.03;
  parts.push({
    origin: new Vector3(0, neckBottom, -0.01), ...partFrame(Y, X),
    profile: capsuleProfile(L.head.y + 0.04 - neckBottom, [0.055, 0.055], [0.048, 0.05]),
    weights: (_x, pos) => (pos.y < L.neck.y ? blend('upperChest', 'neck', pos.y, neckBottom, L.neck.y) : blend('neck', 'head', pos.y, L.neck.y + 0.02, L.head.y + 0.02)),
    color: () => skin,
  });
  const headCenter = new Vector3(0, L.head.y + 0.1, 0.012);
  parts.push({
    origin: new Vector3(0, headCenter.y - 0.12, headCenter.z), ...partFrame(Y, X), profile: ellipsoidProfile(0.12, 0.088, 0.102, 18),
    weights: () => [[bone('head'), 1]],
    color: (_x, pos) => {
      const dy = pos.y - headCenter.y;
      const dz = pos.z - headCenter.z;
      return dy > 0.065 || (dy > -0.02 && dz < 0.02) || (dy > 0.035 && dz < 0.07) ? hair : skin;
    },
  });
  for (const sx of [-1, 1]) {
    parts.push({
      origin: new Vector3(sx * 0.034, headCenter.y + 0.012, headCenter.z + 0.082), ...partFrame(Z, X), profile: ellipsoidProfile(0.011, 0.014, 0.011, 8),
      weights: () => [[bone('head'), 1]], color: () => dark,
    });
  }
  parts.push({
    origin: new Vector3(0, headCenter.y - 0.02, headCenter.z + 0.09), ...partFrame(Z, X), profile: ellipsoidProfile(0.018, 0.013, 0.016, 8),
    weights: () => [[bone('head'), 1]], color: () => skin,
  });

  for (const [side, sx] of [['left', 1], ['right', -1]] as const) {
    const r = (role: string) => `${side}${role}` as BoneRole;
    // Arm, shoulder to wrist, along ±X.
    const armStart = L[r('UpperArm')].x - sx * 0.05;
    const elbowX = Math.abs(L[r('LowerArm')].x);
    const wristX = Math.abs(L[r('Hand')].x);
    const a0 = Math.abs(armStart);
    parts.push({
      origin: new Vector3(armStart, shoulderY, 0), ...partFrame(new Vector3(sx, 0, 0), Y),
      profile: lerpRings([[0, 0.058, 0.055], [0.06, 0.052, 0.05], [(elbowX - a0) * 0.7, 0.044, 0.042], [elbowX - a0, 0.036, 0.036],
        [(elbowX - a0) + (wristX - elbowX) * 0.3, 0.041, 0.038], [wristX - a0, 0.028, 0.024]], 20),
      weights: (_x, pos) => {
        const x = Math.abs(pos.x);
        if (x < Math.abs(L[r('UpperArm')].x) + 0.02) return blend(r('Shoulder'), r('UpperArm'), x, a0, Math.abs(L[r('UpperArm')].x) + 0.02);
        if (x < elbowX + 0.05) return blend(r('UpperArm'), r('LowerArm'), x, elbowX - 0.05, elbowX + 0.05);
        return blend(r('LowerArm'), r('Hand'), x, wristX - 0.03, wristX + 0.01);
      },
      color: (_x, pos) => (Math.abs(pos.x) < Math.abs(L[r('UpperArm')].x) + p.upperArm * 0.45 ? shirt : skin),
    });
    // Hand, a mitten.
    parts.push({
      origin: new Vector3(sx * (wristX - 0.015), shoulderY, 0.0), ...partFrame(new Vector3(sx, 0, 0), Y),
      profile: ellipsoidProfile(Math.max(p.hand, 0.06) * 0.5 + 0.04, 0.025, 0.047, 12),
      weights: (_x, pos) => blend(r('LowerArm'), r('Hand'), Math.abs(pos.x), wristX - 0.02, wristX + 0.01),
      color: () => skin,
    });
    // Leg, hip to ankle, along −Y.
    const legTop = hipY + 0.06;
    const kneeY = L[r('LowerLeg')].y;
    const ankleY = L[r('Foot')].y;
    const hx = L[r('UpperLeg')].x;
    parts.push({
      origin: new Vector3(hx, legTop, 0), ...partFrame(new Vector3(0, -1, 0), X),
      profile: lerpRings([[0, 0.092, 0.092], [0.12, 0.085, 0.088], [legTop - kneeY - 0.04, 0.056, 0.058], [legTop - kneeY, 0.05, 0.052],
        [legTop - kneeY + 0.12, 0.054, 0.058], [legTop - ankleY, 0.036, 0.038]], 24),
      weights: (_x, pos) => {
        if (pos.y > hipY - 0.04) return blend(r('UpperLeg'), 'hips', pos.y, hipY - 0.04, legTop);
        if (pos.y > kneeY - 0.05) return blend(r('LowerLeg'), r('UpperLeg'), pos.y, kneeY - 0.05, kneeY + 0.05);
        return blend(r('Foot'), r('LowerLeg'), pos.y, ankleY - 0.01, ankleY + 0.04);
      },
      color: () => trousers,
    });
    // Foot (a shoe), heel to toe along +Z.
    const toeZ = L[r('Toes')].z;
    parts.push({
      origin: new Vector3(hx, 0.045, -0.06), ...partFrame(Z, X),
      profile: lerpRings([[0, 0.042, 0.04], [0.08, 0.048, 0.045], [toeZ + 0.04, 0.05, 0.03], [toeZ + 0.1, 0.04, 0.022]], 10),
      weights: (_x, pos) => (pos.z < 0.04 ? blend(r('LowerLeg'), r('Foot'), pos.y, ankleY + 0.01, ankleY - 0.02) : blend(r('Foot'), r('Toes'), pos.z, toeZ - 0.03, toeZ + 0.02)),
      color: () => shoe,
    });
  }
  return parts;
}

/** Builds the default character; pass the motion's skeleton to size it like the dancer. */
export function createDefaultCharacter(skeleton?: SkeletonDefinition, options: DefaultCharacterOptions = {}): Character {
  const proportions = { ...(skeleton ? proportionsFromSkeleton(skeleton, options.referencePose) : DEFAULT_PROPORTIONS), ...options.proportions };
  const layout = restLayout(proportions);
  const bones = BONES.map((role) => {
    const b = new Bone();
    b.name = MIXAMO_NAME[role];
    return b;
  });
  BONES.forEach((role, i) => {
    const parentRole = PARENT[role];
    const world = layout[role];
    if (parentRole) {
      bones[bone(parentRole)].add(bones[i]);
      bones[i].position.subVectors(world, layout[parentRole]); // rest rotations are identity
    } else bones[i].position.copy(world);
  });
  const geometry = buildBodyGeometry(bodyParts(layout, proportions, options.shirt ?? new Color(0x3f7fbf), options.trousers ?? new Color(0x2e3a4f)));
  const material = new MeshStandardMaterial({ vertexColors: true, roughness: 0.62, metalness: 0.0 });
  const mesh = new SkinnedMesh(geometry, material);
  mesh.name = 'DefaultCharacterBody';
  mesh.castShadow = true;
  mesh.receiveShadow = true;
  // The bind-pose bounds do not follow the dance across the floor.
  mesh.frustumCulled = false;
  const root = new Group();
  root.name = 'DefaultCharacter';
  root.add(mesh);
  mesh.add(bones[0]);
  mesh.bind(new Skeleton(bones));
  root.updateMatrixWorld(true);
  return {
    name: 'Default dancer', kind: 'default', object: root, rig: findMixamoRig(root, 'The default character'),
    afterPose: () => undefined,
    dispose: () => disposeObjectTree(root),
  };
}
