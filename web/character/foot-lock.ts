// Feet that stay put while they carry weight. A foot is in contact on a motion frame when
// it is low and slow; during contact its ankle is locked at the world position where the
// contact began, and two-bone IK on the leg reaches it, blended in and out over a frame.
import { Quaternion, Vector3, type Object3D } from 'three';
import type { DanceMotion, Seconds } from '../motion/types.ts';
import type { HumanoidRig } from './humanoid.ts';

export interface FootContactOptions {
  /** Foot's lowest point above the motion's floor, metres (motion space). */
  maxHeightMetres?: number;
  /** Horizontal speed of the foot, metres per second (motion space). */
  maxSpeedMetresPerSecond?: number;
}

const DEFAULTS = { maxHeightMetres: 0.05, maxSpeedMetresPerSecond: 0.35 } as const;

/** Per-frame contact flags of both feet, computed as frames arrive. */
export class FootContacts {
  /** (frames) 1 = in contact, per foot. */
  left = new Float32Array(0);
  right = new Float32Array(0);
  private computed = 0;
  private readonly options: Required<FootContactOptions>;
  private readonly j: { heel: number; toe: number }[];

  constructor(motion: DanceMotion, readonly floorY: number, options: FootContactOptions = {}) {
    this.options = { ...DEFAULTS, ...options };
    const n = (name: string) => motion.skeleton.jointNames.indexOf(name);
    this.j = [{ heel: n('left_heel'), toe: n('left_toe') }, { heel: n('right_heel'), toe: n('right_toe') }];
  }

  /** Extends the flags to the motion's current frame count (only frames whose neighbours exist). */
  refresh(motion: DanceMotion): void {
    const frames = motion.frameCount;
    if (this.left.length < frames) {
      const grow = (old: Float32Array) => { const a = new Float32Array(Math.max(frames, old.length * 2)); a.set(old); return a; };
      this.left = grow(this.left);
      this.right = grow(this.right);
    }
    const last = motion.complete ? frames : frames - 1; // the last streamed frame lacks a successor
    const stride = motion.skeleton.jointNames.length * 3;
    const p = motion.positions;
    for (let k = Math.max(this.computed - 1, 0); k < last; k++) {
      const a = Math.max(k - 1, 0) * stride;
      const b = Math.min(k + 1, frames - 1) * stride;
      const span = (b - a) / stride / motion.fps;
      for (let side = 0; side < 2; side++) {
        const { heel, toe } = this.j[side];
        const h = k * stride;
        const height = Math.min(p[h + heel * 3 + 1], p[h + toe * 3 + 1]) - this.floorY;
        const dx = (p[b + heel * 3] + p[b + toe * 3] - p[a + heel * 3] - p[a + toe * 3]) / 2;
        const dz = (p[b + heel * 3 + 2] + p[b + toe * 3 + 2] - p[a + heel * 3 + 2] - p[a + toe * 3 + 2]) / 2;
        const speed = span > 0 ? Math.hypot(dx, dz) / span : 0;
        const contact = height < this.options.maxHeightMetres && speed < this.options.maxSpeedMetresPerSecond ? 1 : 0;
        (side === 0 ? this.left : this.right)[k] = contact;
      }
    }
    this.computed = Math.max(this.computed, last);
  }

  /** Contact weight of one foot at a time, in [0, 1], smooth between frames. */
  weight(side: 0 | 1, timeSeconds: Seconds, fps: number): number {
    const flags = side === 0 ? this.left : this.right;
    if (this.computed === 0) return 0;
    const x = Math.min(Math.max(timeSeconds * fps, 0), this.computed - 1);
    const k = Math.floor(x);
    const u = x - k;
    const w = flags[k] * (1 - u) + flags[Math.min(k + 1, this.computed - 1)] * u;
    return w * w * (3 - 2 * w);
  }
}

const qa = new Quaternion();
const qb = new Quaternion();
const qFoot = new Quaternion();
const va = new Vector3();
const vb = new Vector3();
const vc = new Vector3();
const hip = new Vector3();
const knee = new Vector3();
const ankle = new Vector3();
const target = new Vector3();
const free = new Vector3();

/** Sets a bone's world rotation (its parent's world matrix must be current). */
function setWorldRotation(bone: Object3D, world: Quaternion): void {
  if (bone.parent) bone.quaternion.copy(bone.parent.getWorldQuaternion(qb).invert().multiply(world));
  else bone.quaternion.copy(world);
  bone.updateMatrixWorld(true);
}

/** Two-bone IK: bends the knee and swings the thigh so the ankle reaches `goal`; the foot keeps its world rotation. */
export function solveLegIk(upper: Object3D, lower: Object3D, foot: Object3D, goal: Vector3): void {
  upper.getWorldPosition(hip);
  lower.getWorldPosition(knee);
  foot.getWorldPosition(ankle);
  foot.getWorldQuaternion(qFoot);
  const a = hip.distanceTo(knee);
  const b = knee.distanceTo(ankle);
  const d = Math.min(Math.max(hip.distanceTo(goal), Math.abs(a - b) + 1e-4), a + b - 1e-4);
  const thigh = va.subVectors(knee, hip);
  const shin = vb.subVectors(ankle, knee);
  const normal = vc.crossVectors(thigh, shin);
  if (normal.lengthSq() > 1e-12 * a * a * b * b) {
    normal.normalize();
    const interiorNow = Math.PI - thigh.angleTo(shin);
    const interiorGoal = Math.acos(Math.min(Math.max((a * a + b * b - d * d) / (2 * a * b), -1), 1));
    setWorldRotation(lower, lower.getWorldQuaternion(qa).premultiply(qb.setFromAxisAngle(normal, interiorNow - interiorGoal)));
    foot.getWorldPosition(ankle);
  }
  va.subVectors(ankle, hip).normalize();
  vb.subVectors(goal, hip).normalize();
  setWorldRotation(upper, upper.getWorldQuaternion(qa).premultiply(qb.setFromUnitVectors(va, vb)));
  setWorldRotation(foot, qFoot);
}

/** How far (× leg length) a locked foot may lag where the motion puts it before the lock is dragged along. */
const MAX_DRIFT_LEGS = 0.1;

/**
 * Holds each foot during contact and keeps ankles above the floor; stateful over time,
 * reset by a seek. A lock never snaps: when the motion's foot moves further than the
 * allowed drift (a pivot, a glide), the lock point is dragged along at that distance.
 */
export class FootLock {
  private readonly locked = [false, false];
  private readonly lockAt = [new Vector3(), new Vector3()];
  private lastTime = Number.NaN;
  private readonly maxDrift: number;

  /** `ankleFloorY`: the ankle bones' height when the rig stands on the floor (rest pose, world). */
  constructor(private readonly rig: HumanoidRig, legLength: number, private readonly ankleFloorY = 0) {
    this.maxDrift = MAX_DRIFT_LEGS * legLength;
  }

  reset(): void {
    this.locked[0] = this.locked[1] = false;
    this.lastTime = Number.NaN;
  }

  /** After the retargeter posed the rig: pins feet in contact (weights from FootContacts). */
  apply(timeSeconds: Seconds, leftWeight: number, rightWeight: number): void {
    // A jump in time (seek, a stall) starts over: the old lock points mean nothing now.
    if (!(timeSeconds >= this.lastTime && timeSeconds - this.lastTime < 0.25)) this.locked[0] = this.locked[1] = false;
    this.lastTime = timeSeconds;
    const b = this.rig.bones;
    for (let side = 0; side < 2; side++) {
      const weight = side === 0 ? leftWeight : rightWeight;
      const foot = side === 0 ? b.leftFoot : b.rightFoot;
      foot.getWorldPosition(free);
      target.copy(free);
      if (weight > 0) {
        const lock = this.lockAt[side];
        if (!this.locked[side]) {
          lock.copy(free);
          lock.y = Math.max(lock.y, this.ankleFloorY);
          this.locked[side] = true;
        }
        const drift = vc.subVectors(lock, free);
        const lag = drift.length();
        if (lag > this.maxDrift) lock.copy(free).addScaledVector(drift, this.maxDrift / lag);
        target.lerp(lock, weight);
      } else this.locked[side] = false;
      // Never through the floor, in contact or not.
      target.y = Math.max(target.y, this.ankleFloorY);
      if (target.distanceToSquared(free) < 1e-10) continue;
      solveLegIk(side === 0 ? b.leftUpperLeg : b.rightUpperLeg, side === 0 ? b.leftLowerLeg : b.rightLowerLeg, foot, target);
    }
  }
}
