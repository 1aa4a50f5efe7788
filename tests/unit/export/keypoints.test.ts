import { describe, expect, test } from 'vitest';
import { PerspectiveCamera, Matrix4 } from 'three';
import {
  COCO18_NAMES, cocoJointIndices, keypointSequence, projectCoco18, type KeypointCamera,
} from '../../../web/export/keypoints.ts';

const NAMES = [
  'head_a', 'head_b', 'spine', 'right_shoulder', 'right_elbow', 'right_wrist', 'right_hand',
  'right_hip', 'right_knee', 'right_ankle', 'right_heel', 'right_toe', 'left_shoulder',
  'left_elbow', 'left_wrist', 'left_hand', 'left_hip', 'left_knee', 'left_ankle', 'left_heel',
  'left_toe', 'left_hand_extra', 'right_hand_extra',
];

/** A person standing at the origin facing +Z (towards a camera on +Z), arms out. */
function standingPose(facingAwayFromCamera = false): Float32Array {
  const p: Record<string, [number, number, number]> = {
    head_a: [-0.08, 1.62, 0], head_b: [0.08, 1.62, 0], spine: [0, 1.1, 0],
    right_shoulder: [-0.2, 1.45, 0], right_elbow: [-0.45, 1.45, 0], right_wrist: [-0.7, 1.45, 0],
    right_hand: [-0.78, 1.45, 0], right_hip: [-0.1, 0.95, 0], right_knee: [-0.1, 0.5, 0],
    right_ankle: [-0.1, 0.08, 0], right_heel: [-0.1, 0.03, -0.05], right_toe: [-0.1, 0.02, 0.15],
    left_shoulder: [0.2, 1.45, 0], left_elbow: [0.45, 1.45, 0], left_wrist: [0.7, 1.45, 0],
    left_hand: [0.78, 1.45, 0], left_hip: [0.1, 0.95, 0], left_knee: [0.1, 0.5, 0],
    left_ankle: [0.1, 0.08, 0], left_heel: [0.1, 0.03, -0.05], left_toe: [0.1, 0.02, 0.15],
    left_hand_extra: [0.6, 1.45, 0], right_hand_extra: [-0.6, 1.45, 0],
  };
  const out = new Float32Array(NAMES.length * 3);
  NAMES.forEach((name, j) => {
    const [x, y, z] = p[name];
    // Turning 180° about Y: (x, z) → (−x, −z).
    out.set(facingAwayFromCamera ? [-x, y, -z] : [x, y, z], j * 3);
  });
  return out;
}

function cameraOnPlusZ(): KeypointCamera {
  const camera = new PerspectiveCamera(40, 640 / 480, 0.1, 100);
  camera.position.set(0, 1.0, 4);
  camera.lookAt(0, 1.0, 0);
  camera.updateMatrixWorld();
  const vp = new Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
  return { viewProjection: vp.elements, position: [0, 1.0, 4], widthPx: 640, heightPx: 480 };
}

const slot = (name: string): number => COCO18_NAMES.indexOf(name);
const point = (kp: number[], name: string): [number, number, number] => {
  const i = slot(name) * 3;
  return [kp[i], kp[i + 1], kp[i + 2]];
};

describe('COCO-18 keypoints', () => {
  test('a dancer facing the camera: their right side appears on the image left, face visible', () => {
    const indices = cocoJointIndices(NAMES);
    const kp = projectCoco18(standingPose(), indices, cameraOnPlusZ());
    expect(kp).toHaveLength(54);
    const [rsx, rsy] = point(kp, 'right_shoulder');
    const [lsx] = point(kp, 'left_shoulder');
    expect(rsx).toBeLessThan(320);
    expect(lsx).toBeGreaterThan(320);
    const [nx, ny, nc] = point(kp, 'neck');
    expect(nx).toBeCloseTo(320, 0);
    expect(ny).toBeCloseTo(rsy, 3);
    // The nose sits between the eyes horizontally, and below them (y grows downwards).
    const nose = point(kp, 'nose');
    const rightEye = point(kp, 'right_eye');
    const leftEye = point(kp, 'left_eye');
    expect(nc).toBe(1);
    expect([nose[2], rightEye[2], leftEye[2]]).toEqual([1, 1, 1]);
    expect(rightEye[0]).toBeLessThan(nose[0]);
    expect(leftEye[0]).toBeGreaterThan(nose[0]);
    expect(nose[1]).toBeGreaterThan(rightEye[1]);
    // Head above the neck, ankles at the bottom.
    expect(nose[1]).toBeLessThan(ny);
    expect(point(kp, 'right_ankle')[1]).toBeGreaterThan(point(kp, 'right_knee')[1]);
  });

  test('ears are assigned by side, whichever head point is called head_a', () => {
    const indices = cocoJointIndices(NAMES);
    const pose = standingPose();
    const swapped = pose.slice();
    swapped.set(pose.subarray(3, 6), 0);
    swapped.set(pose.subarray(0, 3), 3);
    const a = projectCoco18(pose, indices, cameraOnPlusZ());
    const b = projectCoco18(swapped, indices, cameraOnPlusZ());
    expect(point(b, 'right_ear')).toEqual(point(a, 'right_ear'));
    expect(point(a, 'right_ear')[0]).toBeLessThan(point(a, 'left_ear')[0]);
  });

  test('facing away from the camera hides the nose and eyes but keeps the ears', () => {
    const kp = projectCoco18(standingPose(true), cocoJointIndices(NAMES), cameraOnPlusZ());
    expect(point(kp, 'nose')).toEqual([0, 0, 0]);
    expect(point(kp, 'right_eye')[2]).toBe(0);
    expect(point(kp, 'left_eye')[2]).toBe(0);
    expect(point(kp, 'right_ear')[2]).toBe(1);
    expect(point(kp, 'left_ear')[2]).toBe(1);
    // Seen from behind, the dancer's right shoulder is on the image right.
    expect(point(kp, 'right_shoulder')[0]).toBeGreaterThan(320);
  });

  test('points behind the camera are reported as not found', () => {
    const camera = cameraOnPlusZ();
    const pose = standingPose();
    for (let i = 0; i < pose.length; i += 3) pose[i + 2] += 10; // the dancer moves behind the camera
    const kp = projectCoco18(pose, cocoJointIndices(NAMES), camera);
    expect(kp.every((v) => v === 0)).toBe(true);
  });

  test('a skeleton without the needed joints gets a message naming them', () => {
    expect(() => cocoJointIndices(NAMES.filter((n) => n !== 'left_knee' && n !== 'head_b')))
      .toThrow(/head_b, left_knee/);
  });

  test('a sequence holds one OpenPose frame per motion frame, in order', () => {
    const first = standingPose();
    const second = standingPose();
    for (let i = 0; i < second.length; i += 3) second[i] += 0.5; // steps to the side
    const positions = new Float32Array(first.length * 2);
    positions.set(first, 0);
    positions.set(second, first.length);
    const sequence = keypointSequence(positions, 2, NAMES, 10, cameraOnPlusZ());
    expect(sequence.frames).toHaveLength(2);
    expect(sequence.keypointNames).toHaveLength(18);
    const [f0, f1] = sequence.frames.map((f) => f.people[0].pose_keypoints_2d);
    expect(point(f1, 'neck')[0]).toBeGreaterThan(point(f0, 'neck')[0] + 20);
    expect(JSON.parse(JSON.stringify(sequence.frames[0]))).toEqual(sequence.frames[0]);
  });
});
