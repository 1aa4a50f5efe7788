// Procedural motion on the canonical 23-joint skeleton, built by forward kinematics from
// animated bone directions, for tests and benchmarks before a trained model exists.
// Shared: the character, generation and export tests all use it.
import { Euler, Quaternion, Vector3 } from 'three';
import type { DanceMotion, SkeletonDefinition } from '../../web/motion/types.ts';

/** Joint names by index, as in docs/ARCHITECTURE.md "Canonical skeleton". */
export const CANONICAL_JOINT_NAMES: readonly string[] = Object.freeze([
  'head_a', 'head_b', 'spine', 'right_shoulder', 'right_elbow', 'right_wrist', 'right_hand',
  'right_hip', 'right_knee', 'right_ankle', 'right_heel', 'right_toe', 'left_shoulder',
  'left_elbow', 'left_wrist', 'left_hand', 'left_hip', 'left_knee', 'left_ankle', 'left_heel',
  'left_toe', 'left_hand_extra', 'right_hand_extra',
]);

// The tree of models/danceanyway/data/skeleton.py (consumers map by name, never by it):
// head points and hips hang from the spine, forearm markers from the elbows, toe from heel.
const PARENT_BY_NAME: Readonly<Record<string, string | null>> = {
  spine: null, head_a: 'spine', head_b: 'spine',
  left_shoulder: 'spine', left_elbow: 'left_shoulder', left_wrist: 'left_elbow', left_hand: 'left_wrist',
  left_hand_extra: 'left_elbow', right_shoulder: 'spine', right_elbow: 'right_shoulder',
  right_wrist: 'right_elbow', right_hand: 'right_wrist', right_hand_extra: 'right_elbow',
  left_hip: 'spine', left_knee: 'left_hip', left_ankle: 'left_knee', left_heel: 'left_ankle',
  left_toe: 'left_heel', right_hip: 'spine', right_knee: 'right_hip', right_ankle: 'right_knee',
  right_heel: 'right_ankle', right_toe: 'right_heel',
};

// Standing rest layout, metres, facing +Z, the person's left along +X, floor at y = 0.
// Legs 0.45 + 0.42, spine → shoulder about 0.33, upper arm 0.28, forearm 0.25; the head
// points are ear-level, head_b on the left (as the data has them in most sequences).
const REST_POSITION: Readonly<Record<string, readonly [number, number, number]>> = {
  spine: [0, 1.07, 0], head_a: [-0.055, 1.55, 0.0], head_b: [0.055, 1.55, 0.0],
  left_shoulder: [0.17, 1.36, 0], left_elbow: [0.21, 1.08, 0], left_wrist: [0.23, 0.83, 0.01],
  left_hand: [0.235, 0.75, 0.015], left_hand_extra: [0.22, 0.97, 0.01],
  left_hip: [0.09, 0.95, 0], left_knee: [0.09, 0.5, 0.0], left_ankle: [0.09, 0.08, 0],
  left_heel: [0.09, 0.02, -0.05], left_toe: [0.09, 0.02, 0.15],
};

function restPosition(name: string): Vector3 {
  const mirrored = name.startsWith('right_');
  const p = REST_POSITION[mirrored ? name.replace('right_', 'left_') : name];
  if (!p) throw new Error(`no rest position for joint "${name}"`);
  return new Vector3(mirrored ? -p[0] : p[0], p[1], p[2]);
}

/** The canonical skeleton with the rest layout's bone lengths (metres). */
export function canonicalSkeleton(): SkeletonDefinition {
  const names = CANONICAL_JOINT_NAMES;
  const parents = names.map((n) => {
    const parent = PARENT_BY_NAME[n];
    return parent === null || parent === undefined ? -1 : names.indexOf(parent);
  });
  const boneChildren = names.map((_, j) => j).filter((j) => parents[j] >= 0);
  const boneLengthsMetres = boneChildren.map((c) =>
    restPosition(names[c]).distanceTo(restPosition(names[parents[c]])),
  );
  return { jointNames: names, parents, boneChildren, boneLengthsMetres };
}

/** Joint angles (radians) of one pose; every field is a rotation of one body segment. */
export interface PoseAngles {
  pelvis: [number, number, number];
  chest: [number, number, number];
  head: [number, number, number];
  /** Per side: shoulder (x: forward swing, z: raise sideways), elbow flexion, wrist. */
  leftArm: [number, number, number]; leftElbow: number;
  rightArm: [number, number, number]; rightElbow: number;
  /** Per side: hip (x: forward swing), knee flexion, ankle. */
  leftLeg: [number, number, number]; leftKnee: number; leftAnkle: number;
  rightLeg: [number, number, number]; rightKnee: number; rightAnkle: number;
  root: [number, number, number];
}

type Segment = 'pelvis' | 'chest' | 'head' | 'upperArm' | 'forearm' | 'thigh' | 'shin' | 'foot';

function segmentOf(name: string): Segment {
  const bare = name.replace(/^(left|right)_/, '');
  switch (bare) {
    case 'hip': return 'pelvis';
    case 'shoulder': return 'chest';
    case 'head_a': case 'head_b': return 'head';
    case 'elbow': return 'upperArm';
    case 'wrist': case 'hand': case 'hand_extra': return 'forearm';
    case 'knee': return 'thigh';
    case 'ankle': return 'shin';
    case 'heel': case 'toe': return 'foot';
    default: throw new Error(`joint "${name}" has no body segment`);
  }
}

const euler = new Euler();
function fromEuler(angles: readonly number[], out: Quaternion): Quaternion {
  return out.setFromEuler(euler.set(angles[0], angles[1], angles[2], 'YXZ'));
}

/** Writes one pose's world positions (joints × 3, metres) into `out` at `offset`. */
export function writePose(skeleton: SkeletonDefinition, a: PoseAngles, out: Float32Array, offset: number): void {
  const names = skeleton.jointNames;
  const pelvis = fromEuler(a.pelvis, new Quaternion());
  const chest = pelvis.clone().multiply(fromEuler(a.chest, new Quaternion()));
  const head = chest.clone().multiply(fromEuler(a.head, new Quaternion()));
  const q = new Quaternion();
  const side = (isLeft: boolean) => {
    const sign = isLeft ? 1 : -1;
    const arm = isLeft ? a.leftArm : a.rightArm;
    const upperArm = chest.clone().multiply(fromEuler([arm[0], 0, sign * arm[1]], q));
    const forearm = upperArm.clone().multiply(fromEuler([-(isLeft ? a.leftElbow : a.rightElbow), sign * arm[2], 0], q));
    const leg = isLeft ? a.leftLeg : a.rightLeg;
    const thigh = pelvis.clone().multiply(fromEuler([-leg[0], sign * leg[2], sign * leg[1]], q));
    const shin = thigh.clone().multiply(fromEuler([isLeft ? a.leftKnee : a.rightKnee, 0, 0], q));
    const foot = shin.clone().multiply(fromEuler([-(isLeft ? a.leftAnkle : a.rightAnkle), 0, 0], q));
    return { upperArm, forearm, thigh, shin, foot };
  };
  const left = side(true);
  const right = side(false);
  const rotationOf = (name: string): Quaternion => {
    const segment = segmentOf(name);
    if (segment === 'pelvis') return pelvis;
    if (segment === 'chest') return chest;
    if (segment === 'head') return head;
    return (name.startsWith('left_') ? left : right)[segment];
  };
  const world: Vector3[] = names.map(() => new Vector3());
  const order = topologicalOrder(skeleton.parents);
  const root = order[0];
  world[root].set(a.root[0], a.root[1], a.root[2]);
  for (const j of order.slice(1)) {
    const parent = skeleton.parents[j];
    const bone = skeleton.boneChildren.indexOf(j);
    const dir = restPosition(names[j]).sub(restPosition(names[parent])).normalize();
    dir.applyQuaternion(rotationOf(names[j]));
    world[j].copy(world[parent]).addScaledVector(dir, skeleton.boneLengthsMetres[bone]);
  }
  world.forEach((p, j) => p.toArray(out, offset + j * 3));
}

/** Joint indices, parents before children. */
export function topologicalOrder(parents: readonly number[]): number[] {
  const order = parents.map((_, j) => j).filter((j) => parents[j] < 0);
  for (let i = 0; i < order.length; i++) {
    parents.forEach((p, j) => { if (p === order[i]) order.push(j); });
  }
  return order;
}

/** Lowest foot point (heel/toe of either foot) of one frame, metres. */
function lowestFootY(skeleton: SkeletonDefinition, positions: Float32Array, offset: number): number {
  let lowest = Infinity;
  for (const name of ['left_heel', 'left_toe', 'right_heel', 'right_toe']) {
    lowest = Math.min(lowest, positions[offset + skeleton.jointNames.indexOf(name) * 3 + 1]);
  }
  return lowest;
}

export interface ProceduralDanceOptions {
  frames: number;
  fps?: number;
  tempoBpm?: number;
  /** Constant travel of the whole body, metres per second along x and z. */
  travelMetresPerSecond?: [number, number];
  /** Height of the sole above the floor when standing (the joints are inside the shoe). */
  soleHeightMetres?: number;
}

/** A simple periodic dance: arms swinging, knees bending, hips swaying; feet on the floor. */
export function proceduralDance(options: ProceduralDanceOptions): DanceMotion {
  const fps = options.fps ?? 10;
  const beatHz = (options.tempoBpm ?? 120) / 60;
  const [vx, vz] = options.travelMetresPerSecond ?? [0, 0];
  const sole = options.soleHeightMetres ?? 0.02;
  return buildMotion(options.frames, fps, (k) => {
    const t = k / fps;
    const w = 2 * Math.PI * beatHz * t;
    const half = w / 2; // alternate sides every other beat
    const bend = 0.25 + 0.2 * (1 - Math.cos(w)); // knees bend on each beat
    return {
      // Small pelvis motion: the legs hang from it, so it would drag the feet along the floor.
      pelvis: [0.015 * Math.sin(w), 0.1 * Math.sin(half), 0.04 * Math.sin(half)],
      chest: [0.1 + 0.05 * Math.sin(w), -0.35 * Math.sin(half), -0.06 * Math.sin(half)],
      head: [0.1 * Math.sin(w + 1), 0.2 * Math.sin(half), 0],
      leftArm: [0.9 * Math.sin(half), 0.5 + 0.4 * Math.sin(w), 0.3], leftElbow: 0.9 + 0.5 * Math.sin(w),
      rightArm: [-0.9 * Math.sin(half), 0.5 + 0.4 * Math.sin(w + Math.PI), 0.3], rightElbow: 0.9 - 0.5 * Math.sin(w),
      // Hip abduction offsets the pelvis roll (same sign on both sides in this angle convention).
      leftLeg: [bend * 0.8, 0.08 - 0.04 * Math.sin(half), 0.1], leftKnee: bend * 1.6, leftAnkle: bend * 0.8,
      rightLeg: [bend * 0.8, 0.08 + 0.04 * Math.sin(half), 0.1], rightKnee: bend * 1.6, rightAnkle: bend * 0.8,
      root: [vx * t + 0.015 * Math.sin(half), 1.07, vz * t],
    };
  }, sole, 60 / (options.tempoBpm ?? 120));
}

/** A seeded generator of uniform numbers in [0, 1) (mulberry32). */
export function seededRandom(seed: number): () => number {
  let s = seed >>> 0;
  return () => {
    s = (s + 0x6d2b79f5) >>> 0;
    let x = Math.imul(s ^ (s >>> 15), 1 | s);
    x = (x + Math.imul(x ^ (x >>> 7), 61 | x)) ^ x;
    return ((x ^ (x >>> 14)) >>> 0) / 4294967296;
  };
}

/** Independent random plausible poses (one per frame), for retargeting accuracy tests. */
export function randomPoses(count: number, seed: number): DanceMotion {
  const r = seededRandom(seed);
  const u = (lo: number, hi: number) => lo + (hi - lo) * r();
  return buildMotion(count, 10, () => ({
    pelvis: [u(-0.3, 0.3), u(-Math.PI, Math.PI), u(-0.25, 0.25)],
    chest: [u(-0.3, 0.5), u(-0.6, 0.6), u(-0.3, 0.3)],
    head: [u(-0.5, 0.5), u(-0.8, 0.8), u(-0.3, 0.3)],
    leftArm: [u(-1.5, 2.5), u(0, 2.6), u(-0.5, 0.5)], leftElbow: u(0.3, 2.2),
    rightArm: [u(-1.5, 2.5), u(0, 2.6), u(-0.5, 0.5)], rightElbow: u(0.3, 2.2),
    leftLeg: [u(-0.4, 1.6), u(-0.1, 0.6), u(-0.3, 0.3)], leftKnee: u(0.2, 2.0), leftAnkle: u(-0.4, 0.6),
    rightLeg: [u(-0.4, 1.6), u(-0.1, 0.6), u(-0.3, 0.3)], rightKnee: u(0.2, 2.0), rightAnkle: u(-0.4, 0.6),
    root: [u(-1, 1), u(0.8, 1.2), u(-1, 1)],
  }), null, 0.5);
}

function buildMotion(
  frames: number, fps: number, anglesAt: (frame: number) => PoseAngles, soleHeightMetres: number | null,
  beatPeriodSeconds: number,
): DanceMotion {
  const skeleton = canonicalSkeleton();
  const joints = skeleton.jointNames.length;
  const positions = new Float32Array(frames * joints * 3); // (frames, joints, 3)
  for (let k = 0; k < frames; k++) {
    const offset = k * joints * 3;
    writePose(skeleton, anglesAt(k), positions, offset);
    if (soleHeightMetres !== null) {
      // Keep the lowest foot point on the floor, as a dancer's weight would.
      const dy = soleHeightMetres - lowestFootY(skeleton, positions, offset);
      for (let j = 0; j < joints; j++) positions[offset + j * 3 + 1] += dy;
    }
  }
  const durationSeconds = frames / fps;
  const beats: number[] = [];
  for (let t = 0; t < durationSeconds; t += beatPeriodSeconds) beats.push(t);
  return {
    skeleton, fps, positions, frameCount: frames, complete: true,
    beatTimesSeconds: Float32Array.from(beats), durationSeconds,
  };
}

/** The largest distance between corresponding points of two flat (x, y, z, …) lists, metres. */
export function largestPointMove(a: ArrayLike<number>, b: ArrayLike<number>): number {
  if (a.length !== b.length) throw new Error(`point lists differ in length (${a.length} vs ${b.length})`);
  let largest = 0;
  for (let i = 0; i + 2 < a.length; i += 3) largest = Math.max(largest, Math.hypot(a[i] - b[i], a[i + 1] - b[i + 1], a[i + 2] - b[i + 2]));
  return largest;
}
