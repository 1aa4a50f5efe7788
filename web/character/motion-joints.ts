// The motion joints the character needs, found by name, and measures taken from a pose.
import type { Vector3 } from 'three';
import type { SkeletonDefinition } from '../motion/types.ts';

/** Motion joints the retargeter reads, by name. */
export const MOTION_JOINTS = [
  'spine', 'head_a', 'head_b',
  'left_shoulder', 'left_elbow', 'left_wrist', 'left_hand', 'right_shoulder', 'right_elbow', 'right_wrist', 'right_hand',
  'left_hip', 'left_knee', 'left_ankle', 'left_heel', 'left_toe', 'right_hip', 'right_knee', 'right_ankle', 'right_heel', 'right_toe',
] as const;
export type JointName = (typeof MOTION_JOINTS)[number];

/** Index of each joint the retargeter needs; an error names the ones missing. */
export function motionJointIndices(skeleton: SkeletonDefinition): Readonly<Record<JointName, number>> {
  const indices = {} as Record<JointName, number>;
  const missing = MOTION_JOINTS.filter((name) => {
    indices[name] = skeleton.jointNames.indexOf(name);
    return indices[name] < 0;
  });
  if (missing.length > 0) throw new Error(`the motion's skeleton lacks the joints ${missing.join(', ')}; expected the canonical 23-joint skeleton (docs/ARCHITECTURE.md)`);
  return indices;
}

/** Reads joint `joint` of a pose (joints × 3) into `out`. */
export function readJoint(pose: Float32Array, joint: number, out: Vector3): Vector3 {
  return out.set(pose[joint * 3], pose[joint * 3 + 1], pose[joint * 3 + 2]);
}

/** Mean hip-to-ankle length of a pose (joints × 3, metres), both legs. */
export function motionLegLength(skeleton: SkeletonDefinition, pose: Float32Array): number {
  const j = motionJointIndices(skeleton);
  const d = (a: number, b: number) => Math.hypot(pose[a * 3] - pose[b * 3], pose[a * 3 + 1] - pose[b * 3 + 1], pose[a * 3 + 2] - pose[b * 3 + 2]);
  return (d(j.left_hip, j.left_knee) + d(j.left_knee, j.left_ankle) + d(j.right_hip, j.right_knee) + d(j.right_knee, j.right_ankle)) / 2;
}
