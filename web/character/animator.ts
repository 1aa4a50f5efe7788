// Drives one character from one motion: sample at the song time, retarget, pin the feet.
import { Vector3 } from 'three';
import { MotionSampler } from '../motion/interpolate.ts';
import type { DanceMotion, Seconds } from '../motion/types.ts';
import type { Character } from './character.ts';
import { FootContacts, FootLock, type FootContactOptions } from './foot-lock.ts';
import { Retargeter, motionJointIndices, motionLegLength } from './retarget.ts';

export interface CharacterAnimatorOptions {
  /** Keep feet planted during contacts (default true). */
  footLock?: boolean;
  contact?: FootContactOptions;
}

/** Frames used to find the motion's floor (its lowest foot point). */
const FLOOR_FRAMES = 100;

export class CharacterAnimator {
  readonly character: Character;
  readonly motion: DanceMotion;
  /** The pose shown now, (joints × 3) motion metres. */
  readonly pose: Float32Array;
  readonly retargeter: Retargeter;
  private readonly sampler: MotionSampler;
  private readonly contacts: FootContacts;
  private readonly footLock: FootLock | null;
  private readonly hipJoints: [number, number];
  private lastTime: Seconds = 0;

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
    const rest = lowestFootRestHeight(character);
    let floorY = Infinity;
    for (let k = 0; k < Math.min(motion.frameCount, FLOOR_FRAMES); k++) {
      for (const joint of [j.left_heel, j.left_toe, j.right_heel, j.right_toe]) floorY = Math.min(floorY, motion.positions[k * stride + joint * 3 + 1]);
    }
    const legLength = motionLegLength(skeleton, first);
    // The rig's lowest foot bone sits `rest` above its floor: the motion's lowest foot point maps there.
    this.retargeter = new Retargeter(character.rig, skeleton, legLength);
    this.retargeter.motionFloorY = floorY - rest / this.retargeter.scale;
    this.contacts = new FootContacts(motion, floorY, options.contact);
    this.footLock = options.footLock === false ? null : new FootLock(character.rig, this.retargeter.rigLegLength);
  }

  /** Poses the character for song time `timeSeconds`; `deltaSeconds` is wall time (VRM springs). */
  update(timeSeconds: Seconds, deltaSeconds = 0): void {
    if (!this.sampler.sample(this.motion, timeSeconds, this.pose)) return;
    this.retargeter.apply(this.pose);
    if (this.footLock) {
      this.contacts.refresh(this.motion);
      const fps = this.motion.fps;
      this.footLock.apply(timeSeconds, this.contacts.weight(0, timeSeconds, fps), this.contacts.weight(1, timeSeconds, fps));
    }
    this.lastTime = timeSeconds;
    this.character.afterPose(deltaSeconds);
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
  return Math.max(Math.min(...heights), 0);
}
