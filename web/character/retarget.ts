// Joint positions → bone rotations for any humanoid rig.
//
// Everything is computed in world space and converted to each bone's parent space at the
// end, so armature nodes with scale or rotation (FBX→glTF's 0.01 Armature, VRM 0.x's
// flipped root) need no special case. Each driven bone gets the world rotation that maps
// its rest frame (aim = towards its child bone, hint = a second body axis) onto the frame
// the motion gives: aim along the generated bone direction, hint from the limb plane.
import { Matrix4, Quaternion, Vector3, type Object3D } from 'three';
import type { SkeletonDefinition } from '../motion/types.ts';
import type { HumanoidRig, HumanoidRole } from './humanoid.ts';
import { motionJointIndices, readJoint, type JointName } from './motion-joints.ts';
import { restoreRestPose } from './rest-pose.ts';
import { frameRotation, smoothstep } from './frames.ts';

export { motionJointIndices, motionLegLength } from './motion-joints.ts';
export { restoreRestPose } from './rest-pose.ts';

type Side = 'left' | 'right';
type Drive =
  | { kind: 'hips' }
  | { kind: 'spine'; fraction: number }
  | { kind: 'limb'; side: 0 | 1; limb: 'arm' | 'leg'; segment: 0 | 1 | 2 }
  | { kind: 'head'; share: number } // share of the head line's twist: neck ½, head 1
  | { kind: 'follow' }; // not driven: keeps its local rotation

interface Node {
  readonly object: Object3D;
  readonly parent: number; // index into nodes, -1 for the top
  readonly drive: Drive;
  readonly restWorld: Quaternion;
  /** Inverse of the rest (aim, hint) frame, world; for driven aim bones. */
  readonly restFrameInverse: Quaternion;
  readonly restAim: Vector3;
  readonly restHint: Vector3;
  readonly world: Quaternion; // this frame's world rotation
}

const UP = new Vector3(0, 1, 0);
const sinDeg = (degrees: number) => Math.sin((degrees * Math.PI) / 180);
// Bend angles over which the limb plane takes over from the carried rest twist: below
// the first the plane is noise. Knees start later: nearly straight legs in dance data
// give planes that swing fast, while a thigh's twist stays close to the pelvis's.
const PLANE_TRUST_SIN = { arm: [sinDeg(8), sinDeg(25)], leg: [sinDeg(15), sinDeg(45)] } as const;
// Above these bends a limb plane is trusted even against the carried twist. Narrower for
// arms: an upper arm swings far from rest (overhead), so its carried twist is less sure.
const BENT_SIN = { arm: [sinDeg(12), sinDeg(25)], leg: [sinDeg(25), sinDeg(45)] } as const;

// Head points closer than this (metres, across the head's aim) give no usable head line.
const HEAD_LINE_SHORT = 0.02;
const HEAD_LINE_LONG = 0.05;

// Per-frame scratch (the retargeter allocates nothing per frame).
const qa = new Quaternion();
const qb = new Quaternion();
const qParent = new Quaternion();
const va = new Vector3();
const vb = new Vector3();
const vc = new Vector3();
const vd = new Vector3();
const vc2 = new Vector3();

/** One side's motion joints (indices) and this frame's twist hints. */
interface SideJoints {
  /** shoulder, elbow, wrist, hand */
  readonly arm: readonly [number, number, number, number];
  /** hip, knee, ankle, toe */
  readonly leg: readonly [number, number, number, number];
  readonly heel: number;
  /** Bend-plane normals, scaled by how much the plane is trusted (0 = straight limb). */
  readonly armHint: Vector3;
  readonly legHint: Vector3;
  /** Sine of the elbow and knee bend angles this frame. */
  armSine: number;
  legSine: number;
  /** Foot lateral axis, cross(toe − heel, ankle − heel). */
  readonly footHint: Vector3;
}

const LIMB_ROLES: Readonly<Record<'arm' | 'leg', readonly [string, string, string]>> = {
  arm: ['UpperArm', 'LowerArm', 'Hand'],
  leg: ['UpperLeg', 'LowerLeg', 'Foot'],
};

export interface RetargeterOptions {
  /** Where the motion's floor is (metres, motion space); the rig's floor is world y = 0. */
  motionFloorY?: number;
}

export class Retargeter {
  /** Rig size over motion size (rig leg length / motion leg length). */
  readonly scale: number;
  /** Rig leg length (hip to ankle, world metres at rest). */
  readonly rigLegLength: number;
  motionFloorY: number;
  private readonly rig: HumanoidRig;
  private readonly j: Readonly<Record<JointName, number>>;
  private readonly nodes: Node[];
  private readonly hipsRestFrameInverse = new Quaternion();
  private readonly chestRestFrameInverse = new Quaternion();
  private readonly restLeft = new Vector3();
  /** Rest offset from mid upper legs to the hips bone, world. */
  private readonly hipsFromPelvis = new Vector3();
  private readonly hipsDelta = new Quaternion();
  private readonly chestDelta = new Quaternion();
  private readonly sides: readonly [SideJoints, SideJoints];
  private readonly jointCount: number;
  private readonly parentInverse = new Matrix4();
  private readonly neck = new Vector3(); // mid-shoulders of the current pose
  private readonly headAim = new Vector3(); // neck → mid head points
  private readonly chestLeft = new Vector3(); // the body's left, turned with the chest
  private readonly headLeft = new Vector3(); // the head's left, from the head points
  /** +1: head_b − head_a points to the left; −1: to the right; 0: unknown (use the chest). */
  headLineSign: -1 | 0 | 1 = 0;

  /** Captures the rig's current pose as its rest pose: build it before animating. */
  constructor(rig: HumanoidRig, skeleton: SkeletonDefinition, motionLegLength: number, options: RetargeterOptions = {}) {
    this.rig = rig;
    const j = (this.j = motionJointIndices(skeleton));
    const side = (s: Side): SideJoints => ({
      arm: [j[`${s}_shoulder`], j[`${s}_elbow`], j[`${s}_wrist`], j[`${s}_hand`]],
      leg: [j[`${s}_hip`], j[`${s}_knee`], j[`${s}_ankle`], j[`${s}_toe`]],
      heel: j[`${s}_heel`], armHint: new Vector3(), legHint: new Vector3(), footHint: new Vector3(), armSine: 0, legSine: 0,
    });
    this.sides = [side('left'), side('right')];
    this.jointCount = skeleton.jointNames.length;
    this.motionFloorY = options.motionFloorY ?? 0;
    const b = rig.bones;
    restoreRestPose(b.hips);
    b.hips.updateWorldMatrix(true, true);
    const pos = (o: Object3D) => o.getWorldPosition(new Vector3());
    const legLength = (side: Side) =>
      pos(b[`${side}UpperLeg`]).distanceTo(pos(b[`${side}LowerLeg`])) + pos(b[`${side}LowerLeg`]).distanceTo(pos(b[`${side}Foot`]));
    this.rigLegLength = (legLength('left') + legLength('right')) / 2;
    if (!(motionLegLength > 0)) throw new Error(`motion leg length must be positive, got ${motionLegLength}`);
    this.scale = this.rigLegLength / motionLegLength;

    this.restLeft.subVectors(pos(b.leftUpperLeg), pos(b.rightUpperLeg)).normalize();
    const forward = new Vector3().crossVectors(this.restLeft, UP).normalize();
    const pelvis = pos(b.leftUpperLeg).add(pos(b.rightUpperLeg)).multiplyScalar(0.5);
    this.hipsFromPelvis.subVectors(pos(b.hips), pelvis);
    frameRotation(this.restLeft, UP, this.hipsRestFrameInverse).invert();
    const shoulderLine = pos(b.leftUpperArm).sub(pos(b.rightUpperArm));
    frameRotation(shoulderLine, UP, this.chestRestFrameInverse).invert();

    const drives = new Map<Object3D, { drive: Drive; role: HumanoidRole }>();
    const spineRoles = (['spine', 'chest', 'upperChest'] as const).filter((r) => b[r]);
    spineRoles.forEach((role, i) => drives.set(b[role]!, { role, drive: { kind: 'spine', fraction: (i + 1) / spineRoles.length } }));
    drives.set(b.hips, { role: 'hips', drive: { kind: 'hips' } });
    drives.set(b.neck, { role: 'neck', drive: { kind: 'head', share: 0.5 } });
    drives.set(b.head, { role: 'head', drive: { kind: 'head', share: 1 } });
    for (const side of ['left', 'right'] as const) {
      for (const limb of ['arm', 'leg'] as const) {
        LIMB_ROLES[limb].forEach((name, segment) => {
          const role = `${side}${name}` as HumanoidRole;
          drives.set(b[role]!, { role, drive: { kind: 'limb', side: side === 'left' ? 0 : 1, limb, segment: segment as 0 | 1 | 2 } });
        });
      }
    }
    // Every node from the hips down to each driven bone, parents first.
    const wanted = new Set<Object3D>();
    for (const object of drives.keys()) {
      for (let o: Object3D | null = object; o && o !== b.hips.parent; o = o.parent) wanted.add(o);
    }
    this.nodes = [];
    const index = new Map<Object3D, number>();
    b.hips.traverse((o) => {
      if (!wanted.has(o)) return;
      const entry = drives.get(o);
      const restWorld = o.getWorldQuaternion(new Quaternion());
      const restAim = new Vector3();
      const restHint = new Vector3();
      const restFrameInverse = new Quaternion();
      if (entry && entry.drive.kind !== 'hips' && entry.drive.kind !== 'spine') {
        const child = this.aimChild(entry.role);
        if (child) restAim.subVectors(pos(child), pos(o)).normalize();
        else restAim.copy(this.nodes[index.get(o.parent!)!]?.restAim ?? UP); // along the parent bone
        if (entry.drive.kind === 'head') restHint.copy(this.restLeft);
        else if (entry.drive.kind === 'limb' && entry.drive.segment === 2 && entry.drive.limb === 'leg') {
          restHint.copy(this.restLeft).negate(); // foot: lateral axis, as cross(toe − heel, ankle − heel)
        } else if (entry.drive.kind === 'limb') {
          // The bend plane's normal: elbows flex forwards, knees backwards.
          const limbAim = entry.drive.segment === 2 ? this.nodes[index.get(o.parent!)!].restAim : restAim;
          const bendTowards = entry.drive.limb === 'arm' ? forward : vd.copy(forward).negate();
          restHint.crossVectors(limbAim, bendTowards).normalize();
        }
        frameRotation(restAim, restHint, restFrameInverse).invert();
      }
      index.set(o, this.nodes.length);
      this.nodes.push({
        object: o, parent: o === b.hips ? -1 : index.get(o.parent!)!, drive: entry?.drive ?? { kind: 'follow' },
        restWorld, restFrameInverse, restAim, restHint, world: new Quaternion(),
      });
    });
  }

  /** The child bone a driven bone points at (null: none, use the parent's direction). */
  private aimChild(role: HumanoidRole): Object3D | null {
    const b = this.rig.bones;
    const next: Partial<Record<HumanoidRole, HumanoidRole>> = {
      neck: 'head', head: 'headTop',
      leftUpperArm: 'leftLowerArm', leftLowerArm: 'leftHand', leftHand: 'leftMiddleProximal',
      rightUpperArm: 'rightLowerArm', rightLowerArm: 'rightHand', rightHand: 'rightMiddleProximal',
      leftUpperLeg: 'leftLowerLeg', leftLowerLeg: 'leftFoot', leftFoot: 'leftToes',
      rightUpperLeg: 'rightLowerLeg', rightLowerLeg: 'rightFoot', rightFoot: 'rightToes',
    };
    const childRole = next[role];
    return (childRole && b[childRole]) || null;
  }

  /**
   * Decides which way the head points' line runs from a motion's frames (joints × 3 each,
   * `frames` of them): the side it agrees with the chest's left in most frames, if clearly.
   * Per motion, not per frame, so a head turned near 90° cannot flip the head over.
   */
  calibrateHead(positions: Float32Array, frames: number): void {
    frames = Math.min(frames, Math.floor(positions.length / (this.jointCount * 3)));
    const j = this.j;
    const stride = this.jointCount * 3;
    let agree = 0;
    let counted = 0;
    for (let k = 0; k < frames; k++) {
      const pose = positions.subarray(k * stride, (k + 1) * stride);
      const line = readJoint(pose, j.head_b, va).sub(readJoint(pose, j.head_a, vb));
      const chest = readJoint(pose, j.left_shoulder, vb).sub(readJoint(pose, j.right_shoulder, vc));
      const d = line.dot(chest) / Math.max(line.length() * chest.length(), 1e-12);
      if (Math.abs(d) < 0.3) continue; // head turned across: says nothing
      counted++;
      if (d > 0) agree++;
    }
    const share = counted > 0 ? agree / counted : 0.5;
    this.headLineSign = counted < 3 ? 0 : share > 0.8 ? 1 : share < 0.2 ? -1 : 0;
  }

  /** Rig world position (metres) of a motion point; used for root and foot targets. */
  toRigWorld(pose: Float32Array, joint: number, out: Vector3): Vector3 {
    const s = this.scale;
    return out.set(pose[joint * 3] * s, (pose[joint * 3 + 1] - this.motionFloorY) * s, pose[joint * 3 + 2] * s);
  }

  /** Poses the rig from one frame of joint positions (joints × 3, motion metres). */
  apply(pose: Float32Array): void {
    const j = this.j;
    // Body frames: hips from the hip line and spine − mid-hips, chest from the shoulder line.
    const hipLine = readJoint(pose, j.left_hip, va).sub(readJoint(pose, j.right_hip, vb));
    const midHips = readJoint(pose, j.left_hip, vb).add(readJoint(pose, j.right_hip, vc)).multiplyScalar(0.5);
    const hipsUp = readJoint(pose, j.spine, vc).sub(midHips);
    frameRotation(hipLine, hipsUp, this.hipsDelta).multiply(this.hipsRestFrameInverse);
    const shoulderLine = readJoint(pose, j.left_shoulder, va).sub(readJoint(pose, j.right_shoulder, vb));
    const neck = readJoint(pose, j.left_shoulder, this.neck).add(readJoint(pose, j.right_shoulder, vc)).multiplyScalar(0.5);
    const chestUp = vc.copy(neck).sub(readJoint(pose, j.spine, vd));
    frameRotation(shoulderLine, chestUp, this.chestDelta).multiply(this.chestRestFrameInverse);
    this.headFrame(pose);
    for (let s = 0; s < 2; s++) {
      const side = this.sides[s];
      side.armSine = limbPlaneNormal(pose, side.arm, side.armHint, PLANE_TRUST_SIN.arm);
      side.legSine = limbPlaneNormal(pose, side.leg, side.legHint, PLANE_TRUST_SIN.leg);
      const heel = readJoint(pose, side.heel, va);
      const toe = readJoint(pose, side.leg[3], vb).sub(heel);
      const ankle = readJoint(pose, side.leg[2], vc).sub(heel);
      side.footHint.crossVectors(toe, ankle);
    }

    const top = this.rig.bones.hips.parent;
    if (top) {
      top.updateWorldMatrix(true, false);
      top.getWorldQuaternion(qParent);
    } else qParent.identity();
    const nodes = this.nodes;
    for (let n = 0; n < nodes.length; n++) {
      const node = nodes[n];
      const parentWorld = node.parent < 0 ? qParent : nodes[node.parent].world;
      const drive = node.drive;
      switch (drive.kind) {
        case 'follow':
          node.world.multiplyQuaternions(parentWorld, node.object.quaternion);
          continue;
        case 'hips':
          node.world.multiplyQuaternions(this.hipsDelta, node.restWorld);
          break;
        case 'spine':
          node.world.slerpQuaternions(this.hipsDelta, this.chestDelta, drive.fraction).multiply(node.restWorld);
          break;
        case 'head':
          this.aimedWorld(node, this.headAim, vb.copy(this.chestLeft).lerp(this.headLeft, drive.share));
          break;
        case 'limb':
          this.limbWorld(node, parentWorld, pose, this.sides[drive.side], drive.limb, drive.segment);
          break;
      }
      node.object.quaternion.copy(qa.copy(parentWorld).invert().multiply(node.world));
    }

    // Root: mid upper legs onto the scaled mid-hips, floors matched.
    const hips = this.rig.bones.hips;
    const target = this.toRigWorld(pose, j.left_hip, va).add(this.toRigWorld(pose, j.right_hip, vb)).multiplyScalar(0.5);
    target.add(vb.copy(this.hipsFromPelvis).applyQuaternion(this.hipsDelta));
    if (top) target.applyMatrix4(this.parentInverse.copy(top.matrixWorld).invert());
    hips.position.copy(target);
    hips.updateMatrixWorld(true);
  }

  /**
   * Head aim (neck → mid head points) and the head's left. The two head points are
   * ear-level but neutral (which one is left is not part of the contract): calibrateHead()
   * finds, once per motion, which way their line points relative to the chest; until
   * then, or when the line is short or along the aim, the chest's left is used.
   */
  private headFrame(pose: Float32Array): void {
    const j = this.j;
    const a = readJoint(pose, j.head_a, va);
    const b = readJoint(pose, j.head_b, vb);
    this.headAim.addVectors(a, b).multiplyScalar(0.5).sub(this.neck);
    this.chestLeft.copy(this.restLeft).applyQuaternion(this.chestDelta);
    const line = b.sub(a);
    const aimLengthSq = this.headAim.lengthSq();
    if (aimLengthSq > 1e-12) line.addScaledVector(this.headAim, -line.dot(this.headAim) / aimLengthSq);
    line.multiplyScalar(this.headLineSign);
    const w = smoothstep(HEAD_LINE_SHORT, HEAD_LINE_LONG, line.length());
    this.headLeft.copy(line.normalize()).multiplyScalar(w).addScaledVector(this.chestLeft, 1 - w);
  }

  private limbWorld(node: Node, parentWorld: Quaternion, pose: Float32Array, side: SideJoints, limb: 'arm' | 'leg', segment: 0 | 1 | 2): void {
    const chain = limb === 'arm' ? side.arm : side.leg;
    const from = chain[segment] * 3;
    const to = chain[segment + 1] * 3;
    const aim = vc.set(pose[to] - pose[from], pose[to + 1] - pose[from + 1], pose[to + 2] - pose[from + 2]);
    const hint = vd;
    if (limb === 'leg' && segment === 2) {
      hint.copy(side.footHint);
      if (hint.lengthSq() < 1e-12) hint.copy(node.restHint).applyQuaternion(parentWorld);
    } else {
      // Rest twist carried along: the parent's rotation since rest, then the shortest swing.
      qb.multiplyQuaternions(parentWorld, qa.copy(this.restParentWorld(node)).invert());
      vb.copy(node.restAim).applyQuaternion(qb);
      qa.setFromUnitVectors(vb.normalize(), va.copy(aim).normalize());
      hint.copy(node.restHint).applyQuaternion(qb).applyQuaternion(qa);
      const measured = limb === 'arm' ? side.armHint : side.legHint;
      const trust = measured.length();
      // Elbows and knees bend one way: a nearly straight limb whose plane normal is opposite
      // to the carried twist is bent backwards by noise, not turned half round. Clear bends
      // are believed whatever the carried twist says (it drifts after large swings).
      const agreement = trust > 0 ? measured.dot(hint.normalize()) / trust : 0;
      const clearBend = smoothstep(BENT_SIN[limb][0], BENT_SIN[limb][1], limb === 'arm' ? side.armSine : side.legSine);
      // Only the upper segment turns to the plane: the lower one and the hand hang from it
      // through a hinge, so their carried twist already is the upper one's.
      const w = segment === 0 ? trust * (smoothstep(0, 0.5, agreement) * (1 - clearBend) + clearBend) : 0;
      if (w > 0) {
        // Turn the carried twist towards the plane's by the share w, about the bone: an even
        // turn, where a weighted sum of two far-apart hints would swing round at one instant.
        const axis = va; // the aim, unit (set above)
        const plane = vb.copy(measured).addScaledVector(axis, -measured.dot(axis));
        hint.addScaledVector(axis, -hint.dot(axis));
        const angle = Math.atan2(vc2.crossVectors(hint, plane).dot(axis), hint.dot(plane));
        hint.applyQuaternion(qa.setFromAxisAngle(axis, angle * w));
      }
    }
    this.aimedWorld(node, aim, hint);
  }

  private restParentWorld(node: Node): Quaternion {
    return node.parent < 0 ? node.restWorld : this.nodes[node.parent].restWorld;
  }

  private aimedWorld(node: Node, aim: Vector3, hint: Vector3): void {
    frameRotation(aim, hint, node.world).multiply(node.restFrameInverse).multiply(node.restWorld);
  }
}

/**
 * Normal of a limb's upper/lower segment plane (chain: root, middle, end joints) into
 * `out`, scaled by how much to trust it: 0 for a straight limb, whose plane is noise.
 * Returns the sine of the bend angle.
 */
function limbPlaneNormal(pose: Float32Array, chain: readonly number[], out: Vector3, trustSin: readonly [number, number]): number {
  const a = chain[0] * 3;
  const m = chain[1] * 3;
  const e = chain[2] * 3;
  va.set(pose[m] - pose[a], pose[m + 1] - pose[a + 1], pose[m + 2] - pose[a + 2]);
  vb.set(pose[e] - pose[m], pose[e + 1] - pose[m + 1], pose[e + 2] - pose[m + 2]);
  out.crossVectors(va, vb);
  const sine = out.length() / Math.max(va.length() * vb.length(), 1e-12);
  out.normalize().multiplyScalar(smoothstep(trustSin[0], trustSin[1], sine));
  return sine;
}

