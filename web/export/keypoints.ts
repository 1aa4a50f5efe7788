// 2D keypoints for pose-to-video tools, in the OpenPose COCO-18 JSON layout, projected
// through a fixed camera. Pure (no three.js), so Node tests it.
//
// Which of our joints fill each COCO-18 point (joints looked up by name):
//   1 Neck        midpoint of right_shoulder and left_shoulder (the doc's "neck")
//   2–4  R shoulder/elbow/wrist   right_shoulder, right_elbow, right_wrist
//   5–7  L shoulder/elbow/wrist   left_shoulder, left_elbow, left_wrist
//   8–10 R hip/knee/ankle         right_hip, right_knee, right_ankle
//   11–13 L hip/knee/ankle        left_hip, left_knee, left_ankle
//   16/17 R/L ear   head_a / head_b, whichever lies farther to the body's right/left:
//                   the two head points are ear-level and ~10 cm apart (skeleton.py),
//                   but neutral in name, so the side is decided per frame.
//   0 Nose, 14/15 R/L eye: derived, as the head has no face points. Head centre c =
//   mid-ears; up u = c − neck; head lateral l = LEar − REar (the body's shoulder line
//   when the ears are too close to tell); forward f = l × u (the doc's facing rule).
//   With r = half the ear distance (clamped to 5–10 cm):
//   nose = c + 1.1·r·f − 0.2·r·u; eyes = c + 0.85·r·f + 0.25·r·u ± 0.4·r·l.
// Confidence: 1 for points we have; a derived face point gets 1 when it faces the
// camera and 0 when it is behind the head, as OpenPose reports hidden points; a
// point behind the camera or outside the image is 0, 0, 0 (OpenPose's "not found").

export const COCO18_NAMES: readonly string[] = Object.freeze([
  'nose', 'neck', 'right_shoulder', 'right_elbow', 'right_wrist', 'left_shoulder',
  'left_elbow', 'left_wrist', 'right_hip', 'right_knee', 'right_ankle', 'left_hip',
  'left_knee', 'left_ankle', 'right_eye', 'left_eye', 'right_ear', 'left_ear',
]);

/** COCO-18 slots filled straight from one of our joints. */
const DIRECT: ReadonlyArray<readonly [number, string]> = [
  [2, 'right_shoulder'], [3, 'right_elbow'], [4, 'right_wrist'],
  [5, 'left_shoulder'], [6, 'left_elbow'], [7, 'left_wrist'],
  [8, 'right_hip'], [9, 'right_knee'], [10, 'right_ankle'],
  [11, 'left_hip'], [12, 'left_knee'], [13, 'left_ankle'],
];
const REQUIRED = ['head_a', 'head_b', ...DIRECT.map(([, name]) => name)];

export interface KeypointCamera {
  /** projection × view, 4×4 column-major (three.js Matrix4.elements order). */
  readonly viewProjection: ArrayLike<number>;
  /** Camera position in world space, metres. */
  readonly position: readonly [number, number, number];
  readonly widthPx: number;
  readonly heightPx: number;
}

/** One frame in OpenPose's per-frame JSON layout (as written by --write_json). */
export interface OpenPoseFrame {
  version: number;
  people: Array<{
    person_id: number[];
    pose_keypoints_2d: number[];
    face_keypoints_2d: number[];
    hand_left_keypoints_2d: number[];
    hand_right_keypoints_2d: number[];
    pose_keypoints_3d: number[];
    face_keypoints_3d: number[];
    hand_left_keypoints_3d: number[];
    hand_right_keypoints_3d: number[];
  }>;
}

export interface KeypointSequence {
  format: 'openpose-coco18';
  keypointNames: readonly string[];
  fps: number;
  widthPx: number;
  heightPx: number;
  frames: OpenPoseFrame[];
}

/** Resolves joint names to indices once; throws naming the joints a skeleton lacks. */
export function cocoJointIndices(jointNames: readonly string[]): Map<string, number> {
  const indices = new Map<string, number>();
  jointNames.forEach((name, index) => indices.set(name, index));
  const missing = REQUIRED.filter((name) => !indices.has(name));
  if (missing.length > 0) {
    throw new Error(`2D keypoints need the joints ${missing.join(', ')}, which this skeleton lacks.`);
  }
  return indices;
}

type Vec3 = [number, number, number];

function at(positions: Float32Array, joint: number): Vec3 {
  return [positions[joint * 3], positions[joint * 3 + 1], positions[joint * 3 + 2]];
}
const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: Vec3, b: Vec3): Vec3 => [
  a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0],
];
const length = (a: Vec3): number => Math.sqrt(dot(a, a));
function normalize(a: Vec3): Vec3 {
  const n = length(a);
  return n > 1e-9 ? [a[0] / n, a[1] / n, a[2] / n] : [0, 0, 0];
}
function combine(base: Vec3, terms: ReadonlyArray<readonly [number, Vec3]>): Vec3 {
  const out: Vec3 = [base[0], base[1], base[2]];
  for (const [k, v] of terms) {
    out[0] += k * v[0];
    out[1] += k * v[1];
    out[2] += k * v[2];
  }
  return out;
}

/** The 18 COCO points in world space plus which of them face the camera. */
export function cocoWorldPoints(
  positions: Float32Array,
  indices: Map<string, number>,
  cameraPosition: readonly [number, number, number],
): { points: Vec3[]; visible: boolean[] } {
  const joint = (name: string): Vec3 => at(positions, indices.get(name) as number);
  const points: Vec3[] = new Array(18);
  const visible: boolean[] = new Array(18).fill(true);
  for (const [slot, name] of DIRECT) points[slot] = joint(name);
  const rightShoulder = joint('right_shoulder');
  const leftShoulder = joint('left_shoulder');
  const neck: Vec3 = combine([0, 0, 0], [[0.5, rightShoulder], [0.5, leftShoulder]]);
  points[1] = neck;

  const bodyLateral = normalize(sub(leftShoulder, rightShoulder));
  let headA = joint('head_a');
  let headB = joint('head_b');
  if (dot(sub(headA, headB), bodyLateral) > 0) [headA, headB] = [headB, headA];
  const rightEar = headA;
  const leftEar = headB;
  points[16] = rightEar;
  points[17] = leftEar;

  const centre: Vec3 = combine([0, 0, 0], [[0.5, rightEar], [0.5, leftEar]]);
  const up = normalize(sub(centre, neck));
  const earSpan = sub(leftEar, rightEar);
  const rawLateral = length(earSpan) > 0.03 ? earSpan : bodyLateral;
  // Make the lateral axis perpendicular to up, so forward is a unit vector.
  const lateral = normalize(combine(rawLateral, [[-dot(rawLateral, up), up]]));
  const forward = normalize(cross(lateral, up));
  const r = Math.min(0.1, Math.max(0.05, 0.5 * length(earSpan)));
  points[0] = combine(centre, [[1.1 * r, forward], [-0.2 * r, up]]);
  points[14] = combine(centre, [[0.85 * r, forward], [0.25 * r, up], [-0.4 * r, lateral]]);
  points[15] = combine(centre, [[0.85 * r, forward], [0.25 * r, up], [0.4 * r, lateral]]);

  const toCamera = normalize(sub([cameraPosition[0], cameraPosition[1], cameraPosition[2]], centre));
  for (const slot of [0, 14, 15, 16, 17]) {
    const outward = normalize(sub(points[slot], centre));
    // Ears stay visible a little past the profile view, as they stick out of the head.
    visible[slot] = dot(outward, toCamera) > (slot >= 16 ? -0.3 : 0);
  }
  return { points, visible };
}

/** (18 × 3) [x px, y px (down), confidence] for one frame of joint positions (joints × 3). */
export function projectCoco18(
  positions: Float32Array,
  indices: Map<string, number>,
  camera: KeypointCamera,
): number[] {
  const { points, visible } = cocoWorldPoints(positions, indices, camera.position);
  const m = camera.viewProjection;
  const out: number[] = new Array(54).fill(0);
  for (let slot = 0; slot < 18; slot++) {
    const [x, y, z] = points[slot];
    const cx = m[0] * x + m[4] * y + m[8] * z + m[12];
    const cy = m[1] * x + m[5] * y + m[9] * z + m[13];
    const cw = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (!(cw > 1e-6) || !visible[slot]) continue;
    const px = ((cx / cw + 1) / 2) * camera.widthPx;
    const py = ((1 - cy / cw) / 2) * camera.heightPx;
    if (px < 0 || py < 0 || px > camera.widthPx || py > camera.heightPx) continue;
    out[slot * 3] = Math.round(px * 1000) / 1000;
    out[slot * 3 + 1] = Math.round(py * 1000) / 1000;
    out[slot * 3 + 2] = 1;
  }
  return out;
}

/**
 * Keypoints for every frame: `positions` is (frameCount × joints × 3) at `fps`.
 * One person per frame, the rest of OpenPose's fields present and empty.
 */
export function keypointSequence(
  positions: Float32Array,
  frameCount: number,
  jointNames: readonly string[],
  fps: number,
  camera: KeypointCamera,
): KeypointSequence {
  const indices = cocoJointIndices(jointNames);
  const stride = jointNames.length * 3;
  const frames: OpenPoseFrame[] = [];
  for (let frame = 0; frame < frameCount; frame++) {
    const pose = positions.subarray(frame * stride, (frame + 1) * stride);
    frames.push({
      version: 1.3,
      people: [{
        person_id: [-1],
        pose_keypoints_2d: projectCoco18(pose, indices, camera),
        face_keypoints_2d: [],
        hand_left_keypoints_2d: [],
        hand_right_keypoints_2d: [],
        pose_keypoints_3d: [],
        face_keypoints_3d: [],
        hand_left_keypoints_3d: [],
        hand_right_keypoints_3d: [],
      }],
    });
  }
  return {
    format: 'openpose-coco18',
    keypointNames: COCO18_NAMES,
    fps,
    widthPx: camera.widthPx,
    heightPx: camera.heightPx,
    frames,
  };
}
