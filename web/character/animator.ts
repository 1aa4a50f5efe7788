// Drives one character from one motion: sample at the song time, retarget, pin the feet.
import { Vector3 } from 'three';
import { MotionSampler } from '../motion/interpolate.ts';
import type { DanceMotion, Seconds } from '../motion/types.ts';
import type { Character } from './character.ts';
import { FootContacts, FootLock, type FootContactOptions } from './foot-lock.ts';
import { motionJointIndices, motionLegLength } from './motion-joints.ts';
import { restoreRestPose } from './rest-pose.ts';
import { Retargeter } from './retarget.ts';
import { SoleGrounding } from './sole.ts';

export interface CharacterAnimatorOptions {
  /** Keep feet planted during contacts (default true). */
  footLock?: boolean;
  contact?: FootContactOptions;
}

/** Frames used to find the motion's floor, and the share of them allowed below it. */
const FLOOR_FRAMES = 600;
const FLOOR_PERCENTILE = 0.05;
/** New frames after which an undecided head-point side is looked at again. */
const HEAD_RECALIBRATE_FRAMES = 50;

/**
 * The motion's floor: a low percentile of each frame's lowest foot point over the frames
 * there are (up to FLOOR_FRAMES), so a few noisy low frames do not lift the whole dance.
 * The engine's dances say where theirs is (`floorY`: 0, motion/grounding.ts) and skip
 * this. The floor places the stick figure and the foot contacts; the rig itself is put on
 * the floor frame by frame by its soles (SoleGrounding).
 */
function motionFloor(motion: DanceMotion, footJoints: readonly number[]): number {
  const stride = motion.skeleton.jointNames.length * 3;
  const frames = Math.min(motion.frameCount, FLOOR_FRAMES);
  const lowest = new Float32Array(frames);
  for (let k = 0; k < frames; k++) {
    let y = Infinity;
    for (const joint of footJoints) y = Math.min(y, motion.positions[k * stride + joint * 3 + 1]);
    lowest[k] = y;
  }
  lowest.sort();
  return lowest[Math.floor((frames - 1) * FLOOR_PERCENTILE)];
}

export class CharacterAnimator {
  readonly character: Character;
  readonly motion: DanceMotion;
  /** The pose shown now, (joints × 3) motion metres. */
  readonly pose: Float32Array;
  readonly retargeter: Retargeter;
  private readonly sampler: MotionSampler;
  private readonly contacts: FootContacts;
  private readonly footLock: FootLock | null;
  private readonly soles: SoleGrounding;
  private readonly footJoints: readonly number[];
  /** Where the motion's floor is, motion metres. */
  private readonly floorY: number;
  private readonly hipJoints: [number, number];
  private lastTime: Seconds = 0;
  private headCalibratedAt = 0;

  /** The motion needs at least one frame (its floor and leg length come from it). */
  constructor(character: Character, motion: DanceMotion, options: CharacterAnimatorOptions = {}) {
    if (motion.frameCount < 1) throw new Error('CharacterAnimator needs a motion with at least one frame; wait for the first frames to arrive');
    this.character = character;
    this.motion = motion;
    const skeleton = motion.skeleton;
    const j = motionJointIndices(skeleton);
    this.hipJoints = [j.left_hip, j.right_hip];
    const stride = skeleton.jointNames.length * 3;
    this.pose = new Float32Array(stride);
    this.sampler = new MotionSampler(skeleton);
    const first = motion.positions.subarray(0, stride);
    restoreRestPose(character.rig.bones.hips); // another animator may have posed this character
    const lowestFootBoneY = lowestFootRestHeight(character);
    this.footJoints = [j.left_heel, j.left_toe, j.right_heel, j.right_toe];
    const floorY = motion.floorY ?? motionFloor(motion, this.footJoints);
    this.floorY = floorY;
    const legLength = motionLegLength(skeleton, first);
    this.retargeter = new Retargeter(character.rig, skeleton, legLength);
    this.calibrateHead();
    // The rig's lowest foot bone sits `sole` above the floor (its rest height, when the rig's
    // origin is at its feet as usual; a rig with its origin elsewhere gets a small default).
    const rigLeg = this.retargeter.rigLegLength;
    const sole = lowestFootBoneY >= 0 && lowestFootBoneY <= 0.15 * rigLeg ? lowestFootBoneY : 0.03 * rigLeg;
    this.retargeter.motionFloorY = floorY - sole / this.retargeter.scale;
    this.soles = new SoleGrounding(character.rig, lowestFootBoneY - sole);
    this.contacts = new FootContacts(motion, floorY, options.contact);
    const b = character.rig.bones;
    const ankleRestY = Math.min(b.leftFoot.getWorldPosition(scratch).y, b.rightFoot.getWorldPosition(scratch).y);
    const ankleFloorY = sole + (ankleRestY - lowestFootBoneY);
    this.footLock = options.footLock === false ? null : new FootLock(character.rig, this.retargeter.rigLegLength, ankleFloorY);
  }

  /** Poses the character for song time `timeSeconds`; `deltaSeconds` is wall time (VRM springs). */
  update(timeSeconds: Seconds, deltaSeconds = 0): void {
    // While streaming, the head points' side may only become clear with more frames.
    if (this.retargeter.headLineSign === 0 && this.motion.frameCount >= this.headCalibratedAt + HEAD_RECALIBRATE_FRAMES) this.calibrateHead();
    if (!this.sampler.sample(this.motion, timeSeconds, this.pose)) return;
    this.retargeter.apply(this.pose);
    let lowest = Infinity;
    for (const joint of this.footJoints) lowest = Math.min(lowest, this.pose[joint * 3 + 1]);
    this.soles.apply((lowest - this.floorY) * this.retargeter.scale);
    if (this.footLock) {
      this.contacts.refresh(this.motion);
      const fps = this.motion.fps;
      this.footLock.apply(timeSeconds, this.contacts.weight(0, timeSeconds, fps), this.contacts.weight(1, timeSeconds, fps));
    }
    this.lastTime = timeSeconds;
    this.character.afterPose(deltaSeconds);
  }

  private calibrateHead(): void {
    this.headCalibratedAt = this.motion.frameCount;
    this.retargeter.calibrateHead(this.motion.positions, this.motion.frameCount);
  }

  get timeSeconds(): Seconds {
    return this.lastTime;
  }

  /** Where the dancer is now (mid-hips, rig world metres), for the camera and the light. */
  centre(out: Vector3): Vector3 {
    const [l, r] = this.hipJoints;
    const p = this.pose;
    return this.retargeter.toRigWorld(p, l, out).add(this.retargeter.toRigWorld(p, r, scratch)).multiplyScalar(0.5);
  }
}

const scratch = new Vector3();

/** Height of the rig's lowest foot bone at rest (toes, else ankles), world metres. */
function lowestFootRestHeight(character: Character): number {
  const b = character.rig.bones;
  const v = new Vector3();
  const heights = [b.leftToes, b.rightToes, b.leftFoot, b.rightFoot].filter((o) => o).map((o) => o!.getWorldPosition(v).y);
  return Math.min(...heights);
}
