// A synthetic Mixamo-named rig, shaped like an FBX→glTF conversion: an "Armature" node
// scaled by 0.01 and turned Z-up → Y-up, bones in centimetres, and every bone with its
// own arbitrary rest orientation (real rigs' bone axes follow no convention we rely on).
import {
  Bone, BufferAttribute, BufferGeometry, CylinderGeometry, Group, Matrix4, MeshStandardMaterial, Object3D, Quaternion, Skeleton,
  SkinnedMesh, Vector3,
} from 'three';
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
  /** Adds a skinned mesh: one rigid cylinder per bone segment, so the rig can be seen. */
  withMesh?: boolean;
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
  if (options.withMesh) root.add(limbMesh(bones));
  root.updateMatrixWorld(true);
  return { root, armature, bones };
}

/** Cylinders from each bone to its children, weighted fully to that bone. */
function limbMesh(bones: Map<HumanoidRole, Bone>): SkinnedMesh {
  const list = [...bones.values()];
  const positions: number[] = [];
  const skinIndex: number[] = [];
  const up = new Vector3(0, 1, 0);
  for (const [index, bone] of list.entries()) {
    const from = bone.getWorldPosition(new Vector3());
    for (const child of bone.children) {
      const to = child.getWorldPosition(new Vector3());
      const length = from.distanceTo(to);
      if (length < 1e-3) continue;
      const part = new CylinderGeometry(0.035, 0.03, length, 8);
      const rotation = new Quaternion().setFromUnitVectors(up, to.clone().sub(from).normalize());
      part.applyMatrix4(new Matrix4().compose(from.clone().lerp(to, 0.5), rotation, new Vector3(1, 1, 1)));
      const triangles = part.toNonIndexed().getAttribute('position');
      for (let i = 0; i < triangles.count; i++) {
        positions.push(triangles.getX(i), triangles.getY(i), triangles.getZ(i));
        skinIndex.push(index, 0, 0, 0);
      }
    }
  }
  // (Merged by hand: BufferGeometryUtils would be one more dependency for the dev server to discover.)
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(new Float32Array(positions), 3));
  geometry.setAttribute('skinIndex', new BufferAttribute(new Uint16Array(skinIndex), 4));
  geometry.setAttribute('skinWeight', new BufferAttribute(new Float32Array(skinIndex.length).map((_, i) => (i % 4 === 0 ? 1 : 0)), 4));
  geometry.computeVertexNormals();
  const mesh = new SkinnedMesh(geometry, new MeshStandardMaterial({ color: 0xb05ad0 }));
  mesh.name = 'FixtureBody';
  mesh.bind(new Skeleton(list));
  return mesh;
}
