// The mirrored image of a pose about the dancer's own mid-plane: left and right limbs
// swap and every bone is reflected across the plane through the spine whose normal is
// the hip line (made horizontal). Reflecting about the body's plane, not a world axis,
// keeps the facing: the mirrored pose faces where the original did, so the motion
// around the beat does not spin.

export interface MirrorSkeleton {
  /** Bone b ends at joint boneChildren[b]. */
  readonly boneChildren: readonly number[];
  /** Joint index pairs (left, right). */
  readonly leftRight: readonly (readonly [number, number])[];
  readonly jointNames: readonly string[];
}

/** For each bone, the bone its mirror image lands on. */
export function mirrorBoneMap(skeleton: MirrorSkeleton): Int32Array {
  const partner = skeleton.jointNames.map((_, j) => j);
  for (const [l, r] of skeleton.leftRight) {
    partner[l] = r;
    partner[r] = l;
  }
  const boneOf = new Map(skeleton.boneChildren.map((c, b) => [c, b]));
  return Int32Array.from(skeleton.boneChildren, (c) => {
    const b = boneOf.get(partner[c]);
    if (b === undefined) throw new Error(`mirror: joint ${skeleton.jointNames[partner[c]]} ends no bone`);
    return b;
  });
}

/** `bones` (bones × 3 unit vectors) mirrored into a new array. */
export function mirrorPose(bones: Float32Array, skeleton: MirrorSkeleton, map: Int32Array = mirrorBoneMap(skeleton)): Float32Array {
  const boneOf = (name: string): number => {
    const j = skeleton.jointNames.indexOf(name);
    const b = skeleton.boneChildren.indexOf(j);
    if (b < 0) throw new Error(`mirror: the skeleton has no ${name} bone`);
    return b;
  };
  const left = boneOf('left_hip');
  const right = boneOf('right_hip');
  // Hip line, horizontal: the mid-plane's normal.
  let nx = bones[left * 3] - bones[right * 3];
  let nz = bones[left * 3 + 2] - bones[right * 3 + 2];
  const n = Math.hypot(nx, nz);
  if (n < 1e-6) {
    nx = 1;
    nz = 0;
  } else {
    nx /= n;
    nz /= n;
  }
  const out = new Float32Array(bones.length);
  for (let b = 0; b < map.length; b++) {
    const x = bones[b * 3];
    const y = bones[b * 3 + 1];
    const z = bones[b * 3 + 2];
    const d = x * nx + z * nz;
    const t = map[b] * 3;
    out[t] = x - 2 * d * nx;
    out[t + 1] = y;
    out[t + 2] = z - 2 * d * nz;
  }
  return out;
}
