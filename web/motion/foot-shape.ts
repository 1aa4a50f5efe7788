// Feet the shape of a human foot. The networks predict each bone's direction on its own,
// so nothing keeps the ankle, heel and toe markers a rigid foot: the shipped networks fold
// it into a stick pointing at the floor in a third to half of the frames (the angle between
// ankle→heel and heel→toe, 104–150° in the capture, down to 20°), and with its tip on the
// floor the dancer stands 10–17 cm too high on straight legs. After RPS, before the
// trajectory network, each foot is put back inside the capture's ranges (spec.json
// `footShape`, measured on the train split at export):
// 1. its angle is clamped, in the plane of its two bones, keeping the ankle→toe direction;
// 2. the shin–sole angle (knee→ankle against heel→toe) is raised to the capture's least
//    by turning the whole foot about the ankle, away from the shin.
// A foot inside both ranges is left as it is. Python twin: models/danceanyway/eval/foot_shape.py
// (the evaluation and bench/reference_generate.py), held equal by the parity tests.

export interface FootShapeSpec {
  /** The angle between the ankle→heel and heel→toe bones, degrees: [least, most]. */
  readonly footAngleDeg: readonly [number, number];
  /** The least angle between the shin (knee→ankle) and the sole (heel→toe), degrees. */
  readonly minShinSoleDeg: number;
}

/** Bone indices (in the pose's bone order) and foot bone lengths of one foot. */
export interface FootBones {
  readonly shin: number;
  readonly heel: number;
  readonly toe: number;
  readonly heelLengthMetres: number;
  readonly toeLengthMetres: number;
}

const DEG = Math.PI / 180;

/** Both feet's bones; a clear error when the skeleton lacks a foot joint. */
export function footBones(joints: readonly string[], boneChildren: readonly number[], boneLengths: readonly number[]): FootBones[] {
  const bone = (name: string): number => {
    const b = boneChildren.indexOf(joints.indexOf(name));
    if (joints.indexOf(name) < 0 || b < 0) throw new Error(`The skeleton has no ${name} joint, so the dancer's feet cannot be shaped.`);
    return b;
  };
  return (['left', 'right'] as const).map((side) => {
    const heel = bone(`${side}_heel`);
    const toe = bone(`${side}_toe`);
    return { shin: bone(`${side}_ankle`), heel, toe, heelLengthMetres: boneLengths[heel], toeLengthMetres: boneLengths[toe] };
  });
}

type Vec = [number, number, number];

const dot = (a: Vec, b: Vec): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: Vec, b: Vec): Vec => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a: Vec): number => Math.hypot(a[0], a[1], a[2]);
const unit = (a: Vec): Vec => {
  const n = Math.max(norm(a), 1e-6);
  return [a[0] / n, a[1] / n, a[2] / n];
};
const angle = (a: Vec, b: Vec): number => Math.acos(Math.min(1, Math.max(-1, dot(a, b))));

/** Rodrigues: v about a unit axis by `radians`. */
function rotate(v: Vec, axis: Vec, radians: number): Vec {
  const c = Math.cos(radians);
  const s = Math.sin(radians);
  const k = cross(axis, v);
  const along = dot(axis, v) * (1 - c);
  return [v[0] * c + k[0] * s + axis[0] * along, v[1] * c + k[1] * s + axis[1] * along, v[2] * c + k[2] * s + axis[2] * along];
}

function read(poses: Float32Array, offset: number): Vec {
  return unit([poses[offset], poses[offset + 1], poses[offset + 2]]);
}

/**
 * Frames [from, to) of `poses` (frames × bones × 3 unit bone vectors), in place: both feet
 * inside `shape`. Returns how many feet were changed.
 */
export function shapeFeet(poses: Float32Array, boneCount: number, feet: readonly FootBones[], shape: FootShapeSpec, from = 0, to = poses.length / (boneCount * 3)): number {
  const [lo, hi] = [shape.footAngleDeg[0] * DEG, shape.footAngleDeg[1] * DEG];
  const minFlex = shape.minShinSoleDeg * DEG;
  let changed = 0;
  for (let t = from; t < to; t++) {
    const base = t * boneCount * 3;
    for (const f of feet) {
      let u = read(poses, base + f.heel * 3);
      let v = read(poses, base + f.toe * 3);
      const shin = read(poses, base + f.shin * 3);
      let moved = false;
      // 1. The foot's own angle, in the plane of its two bones, around its reach.
      const a = angle(u, v);
      const target = Math.min(hi, Math.max(lo, a));
      if (target !== a) {
        const l1 = f.heelLengthMetres;
        const l2 = f.toeLengthMetres;
        const reach = unit([l1 * u[0] + l2 * v[0], l1 * u[1] + l2 * v[1], l1 * u[2] + l2 * v[2]]);
        let normal = cross(u, v);
        if (norm(normal) < 1e-3) normal = cross(reach, shin); // the bones (nearly) in line: the shin's plane
        normal = unit(normal);
        const side = cross(normal, reach);
        const sign = dot(u, side) >= 0 ? 1 : -1;
        const length = Math.sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * Math.cos(target));
        const cosB = Math.min(1, Math.max(-1, (l1 + l2 * Math.cos(target)) / length));
        const sinB = Math.sqrt(1 - cosB * cosB);
        u = [0, 1, 2].map((i) => cosB * reach[i] + sign * sinB * side[i]) as Vec;
        v = unit([0, 1, 2].map((i) => length * reach[i] - l1 * u[i]) as Vec);
        moved = true;
      }
      // 2. The ankle's bend: the sole turned away from the shin, the foot kept rigid.
      const flex = angle(shin, v);
      if (flex < minFlex) {
        let axis = cross(shin, v);
        if (norm(axis) < 1e-3) axis = cross(u, v); // sole along the shin: turn about the foot's normal
        if (norm(axis) < 1e-3) axis = [1, 0, 0];
        axis = unit(axis);
        u = rotate(u, axis, minFlex - flex);
        v = rotate(v, axis, minFlex - flex);
        moved = true;
      }
      if (!moved) continue;
      changed++;
      poses.set(u, base + f.heel * 3);
      poses.set(v, base + f.toe * 3);
    }
  }
  return changed;
}
