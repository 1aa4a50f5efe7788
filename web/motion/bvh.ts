// BVH export of a dance (opens in Blender: File › Import › Motion Capture (.bvh)) and a
// reader used by the tests to check that the file's FK reproduces the positions.
//
// Layout: one BVH JOINT per bone, named after the skeleton joint the bone ends at and
// placed at the bone's parent joint; its children sit at the bone's rest vector
// (length × rest direction), so its rotation alone points that one bone. A plain
// joint-per-joint hierarchy cannot do that where a joint has several children (the
// spine's six, the elbows' two) whose relative angles change from frame to frame.
// Rest pose: the dance's first frame. Rotations are parallel-transported from frame to
// frame (the smallest turn each step), so twist never flips.
import type { DanceMotion } from './types.ts';
import { positionsToBones } from './fk.ts';

type Vec3 = [number, number, number];
/** Quaternion [w, x, y, z]. */
type Quat = [number, number, number, number];

const qmul = (a: Quat, b: Quat): Quat => [
  a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
  a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
  a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
  a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
];
const qconj = (q: Quat): Quat => [q[0], -q[1], -q[2], -q[3]];
function qnormalize(q: Quat): Quat {
  const n = Math.hypot(...q);
  return [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
}

/** The smallest rotation taking unit vector a onto unit vector b. */
function arc(a: Vec3, b: Vec3): Quat {
  const dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  if (dot < -0.999999) {
    // Opposite: turn half way round any axis perpendicular to a.
    const axis: Vec3 = Math.abs(a[0]) < 0.9 ? [0, -a[2], a[1]] : [a[2], 0, -a[0]];
    const n = Math.hypot(...axis);
    return [0, axis[0] / n, axis[1] / n, axis[2] / n];
  }
  return qnormalize([1 + dot, a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]);
}

function quatToMatrix(q: Quat): number[] {
  const [w, x, y, z] = q;
  return [
    1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
    2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
    2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
  ];
}

/** Euler angles (degrees) for BVH channels "Zrotation Xrotation Yrotation": R = Rz·Rx·Ry. */
function matrixToZxyDegrees(m: number[]): Vec3 {
  const deg = 180 / Math.PI;
  const sx = Math.max(-1, Math.min(1, m[7]));
  const x = Math.asin(sx);
  if (Math.abs(sx) < 0.999999) return [Math.atan2(-m[1], m[4]) * deg, x * deg, Math.atan2(-m[6], m[8]) * deg];
  return [0, x * deg, Math.atan2(m[2], m[0]) * deg];
}

const num = (v: number, digits: number): string => {
  const s = v.toFixed(digits);
  return s === `-${(0).toFixed(digits)}` ? (0).toFixed(digits) : s;
};

/** Writes `motion` (complete or not: its first frameCount frames) as BVH text. */
export function writeBvh(motion: DanceMotion): string {
  const { jointNames, parents, boneChildren, boneLengthsMetres } = motion.skeleton;
  const J = parents.length;
  const B = boneChildren.length;
  const frames = motion.frameCount;
  if (frames < 1) throw new Error('writeBvh: the dance has no frames yet');
  const root = parents.indexOf(-1);
  const boneOfJoint = new Int32Array(J).fill(-1);
  boneChildren.forEach((c, b) => (boneOfJoint[c] = b));
  const dirs = positionsToBones(motion.skeleton, motion.positions, frames, new Float32Array(frames * B * 3));
  const dir = (f: number, b: number): Vec3 => [dirs[(f * B + b) * 3], dirs[(f * B + b) * 3 + 1], dirs[(f * B + b) * 3 + 2]];
  const childBones = (joint: number): number[] => boneChildren.flatMap((c, b) => (parents[c] === joint ? [b] : []));

  // Hierarchy, depth first; `order` is the channel order of the MOTION lines.
  const lines: string[] = ['HIERARCHY'];
  const order: number[] = [];
  const rest = (b: number): string => dir(0, b).map((v) => num(v * boneLengthsMetres[b], 6)).join(' ');
  const writeBone = (b: number, parentBone: number, depth: number): void => {
    const pad = '  '.repeat(depth);
    const offset = parentBone < 0 ? '0.000000 0.000000 0.000000' : rest(parentBone);
    lines.push(`${pad}JOINT ${jointNames[boneChildren[b]]}`, `${pad}{`, `${pad}  OFFSET ${offset}`, `${pad}  CHANNELS 3 Zrotation Xrotation Yrotation`);
    order.push(b);
    const kids = childBones(boneChildren[b]);
    if (kids.length === 0) lines.push(`${pad}  End Site`, `${pad}  {`, `${pad}    OFFSET ${rest(b)}`, `${pad}  }`);
    for (const k of kids) writeBone(k, b, depth + 1);
    lines.push(`${pad}}`);
  };
  lines.push(`ROOT ${jointNames[root]}`, '{', '  OFFSET 0.000000 0.000000 0.000000', '  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation');
  for (const b of childBones(root)) writeBone(b, -1, 1);
  lines.push('}', 'MOTION', `Frames: ${frames}`, `Frame Time: ${num(1 / motion.fps, 6)}`);

  const world: Quat[] = Array.from({ length: B }, (): Quat => [1, 0, 0, 0]);
  const parentBoneOf = boneChildren.map((c) => boneOfJoint[parents[c]]);
  const row: string[] = [];
  for (let f = 0; f < frames; f++) {
    if (f > 0) for (let b = 0; b < B; b++) world[b] = qnormalize(qmul(arc(dir(f - 1, b), dir(f, b)), world[b]));
    const p = (f * J + root) * 3;
    row.length = 0;
    row.push(num(motion.positions[p], 6), num(motion.positions[p + 1], 6), num(motion.positions[p + 2], 6), '0.0000', '0.0000', '0.0000');
    for (const b of order) {
      const parent = parentBoneOf[b];
      const local = parent < 0 ? world[b] : qmul(qconj(world[parent]), world[b]);
      for (const angle of matrixToZxyDegrees(quatToMatrix(local))) row.push(num(angle, 5));
    }
    lines.push(row.join(' '));
  }
  return `${lines.join('\n')}\n`;
}

export interface BvhJoint {
  readonly name: string;
  readonly parent: number;
  readonly offset: Vec3;
  readonly channels: readonly string[];
  /** End Site offset, if the joint has one. */
  readonly endSite: Vec3 | null;
}

export interface BvhClip {
  readonly joints: readonly BvhJoint[];
  readonly frameTimeSeconds: number;
  /** frames × (sum of channel counts), in the file's order. */
  readonly frames: readonly (readonly number[])[];
}

/** Deeper than any skeleton; bounds the recursion on a damaged file. */
const MAX_BVH_DEPTH = 256;

/** Parses BVH text; throws with the line number on malformed input. */
export function parseBvh(text: string): BvhClip {
  const tokens = text.split(/\s+/).filter(Boolean);
  let i = 0;
  const next = (): string => {
    if (i >= tokens.length) throw new Error('BVH: unexpected end of file');
    return tokens[i++];
  };
  const expect = (word: string): void => {
    const got = next();
    if (got !== word) throw new Error(`BVH: expected "${word}", got "${got}" (token ${i})`);
  };
  const vec = (): Vec3 => [Number(next()), Number(next()), Number(next())];
  // Counts are checked before anything is allocated from them: a damaged file must get a
  // "BVH:" error, not a RangeError or an allocation of its claimed size.
  const count = (field: string, max: number): number => {
    const token = next();
    const value = Number(token);
    if (!Number.isInteger(value) || value < 0 || value > max) throw new Error(`BVH: ${field} must be a whole number from 0 to ${max}, got "${token}" (token ${i})`);
    return value;
  };
  const joints: BvhJoint[] = [];
  const readJoint = (parent: number, depth: number): void => {
    if (depth > MAX_BVH_DEPTH) throw new Error(`BVH: joints nested deeper than ${MAX_BVH_DEPTH} levels`);
    const name = next();
    expect('{');
    expect('OFFSET');
    const offset = vec();
    expect('CHANNELS');
    const channels = Array.from({ length: count('CHANNELS', 6) }, next);
    const index = joints.length;
    const joint = { name, parent, offset, channels, endSite: null as Vec3 | null };
    joints.push(joint);
    for (;;) {
      const word = next();
      if (word === '}') return;
      if (word === 'JOINT') readJoint(index, depth + 1);
      else if (word === 'End') {
        expect('Site');
        expect('{');
        expect('OFFSET');
        joint.endSite = vec();
        expect('}');
      } else throw new Error(`BVH: unexpected "${word}" in joint ${name}`);
    }
  };
  expect('HIERARCHY');
  expect('ROOT');
  readJoint(-1, 0);
  expect('MOTION');
  expect('Frames:');
  const frameCount = count('Frames:', Number.MAX_SAFE_INTEGER);
  expect('Frame');
  expect('Time:');
  const frameTimeSeconds = Number(next());
  const width = joints.reduce((s, j) => s + j.channels.length, 0);
  if (frameCount * width > tokens.length - i) {
    throw new Error(`BVH: Frames: ${frameCount} needs ${frameCount * width} values, the file has ${tokens.length - i} (truncated?)`);
  }
  const frames = Array.from({ length: frameCount }, () => Array.from({ length: width }, () => Number(next())));
  return { joints, frameTimeSeconds, frames };
}

function axisQuat(axis: string, degrees: number): Quat {
  const h = (degrees * Math.PI) / 360;
  const s = Math.sin(h);
  if (axis === 'X') return [Math.cos(h), s, 0, 0];
  if (axis === 'Y') return [Math.cos(h), 0, s, 0];
  return [Math.cos(h), 0, 0, s];
}

function rotate(q: Quat, v: Vec3): Vec3 {
  const r = qmul(qmul(q, [0, v[0], v[1], v[2]]), qconj(q));
  return [r[1], r[2], r[3]];
}

/**
 * World positions of one frame: for every joint its position and the end of its segment
 * (its End Site, or its first child's position), in file order.
 */
export function bvhFramePositions(clip: BvhClip, frame: number): { position: Vec3; tail: Vec3 }[] {
  const values = clip.frames[frame];
  let c = 0;
  const world: { position: Vec3; rotation: Quat }[] = [];
  for (const joint of clip.joints) {
    let position: Vec3 = [...joint.offset];
    let rotation: Quat = [1, 0, 0, 0];
    for (const channel of joint.channels) {
      const v = values[c++];
      if (channel.endsWith('position')) position['XYZ'.indexOf(channel[0])] += v;
      else rotation = qmul(rotation, axisQuat(channel[0], v));
    }
    if (joint.parent >= 0) {
      const p = world[joint.parent];
      const o = rotate(p.rotation, position);
      position = [p.position[0] + o[0], p.position[1] + o[1], p.position[2] + o[2]];
      rotation = qmul(p.rotation, rotation);
    }
    world.push({ position, rotation });
  }
  return clip.joints.map((joint, j) => {
    const child = clip.joints.findIndex((k) => k.parent === j);
    if (child >= 0) return { position: world[j].position, tail: world[child].position };
    const end = rotate(world[j].rotation, joint.endSite ?? [0, 0, 0]);
    const p = world[j].position;
    return { position: p, tail: [p[0] + end[0], p[1] + end[1], p[2] + end[2]] };
  });
}
