// Forward kinematics: unit bone vectors + bone lengths + root path → world joint positions.
import type { SkeletonDefinition } from './types.ts';

/** Precomputed traversal of a skeleton; `apply` allocates nothing per frame. */
export class ForwardKinematics {
  readonly jointCount: number;
  readonly boneCount: number;
  readonly rootJoint: number;
  /** Bone indices ordered so that every parent joint is placed before its children. */
  private readonly order: Int32Array;
  private readonly childOf: Int32Array;
  private readonly parentOf: Int32Array;
  private readonly lengths: Float32Array;

  constructor(skeleton: SkeletonDefinition) {
    const { parents, boneChildren, boneLengthsMetres } = skeleton;
    this.jointCount = parents.length;
    this.boneCount = boneChildren.length;
    if (boneLengthsMetres.length !== this.boneCount) {
      throw new Error(`skeleton: ${this.boneCount} bones but ${boneLengthsMetres.length} bone lengths`);
    }
    this.rootJoint = parents.indexOf(-1);
    if (this.rootJoint < 0) throw new Error('skeleton: no root joint (parent -1)');
    this.childOf = Int32Array.from(boneChildren);
    this.parentOf = Int32Array.from(boneChildren, (c) => parents[c]);
    this.lengths = Float32Array.from(boneLengthsMetres);
    const placed = new Uint8Array(this.jointCount);
    placed[this.rootJoint] = 1;
    const order: number[] = [];
    while (order.length < this.boneCount) {
      const before = order.length;
      for (let b = 0; b < this.boneCount; b++) {
        if (!placed[this.childOf[b]] && placed[this.parentOf[b]]) {
          order.push(b);
          placed[this.childOf[b]] = 1;
        }
      }
      if (order.length === before) throw new Error('skeleton: the parent list is not a tree rooted at the root joint');
    }
    this.order = Int32Array.from(order);
  }

  /**
   * Writes frames [0, frameCount) of `bones` (frames × bones × 3 unit vectors) and
   * `root` (frames × 3, metres) as joint positions into `out` (frames × joints × 3),
   * starting at output frame `outFrame`.
   */
  apply(bones: Float32Array, root: Float32Array, frameCount: number, out: Float32Array, outFrame = 0): void {
    const J3 = this.jointCount * 3;
    const B3 = this.boneCount * 3;
    for (let f = 0; f < frameCount; f++) {
      const o = (outFrame + f) * J3;
      const bo = f * B3;
      out[o + this.rootJoint * 3] = root[f * 3];
      out[o + this.rootJoint * 3 + 1] = root[f * 3 + 1];
      out[o + this.rootJoint * 3 + 2] = root[f * 3 + 2];
      for (let i = 0; i < this.order.length; i++) {
        const b = this.order[i];
        const c = o + this.childOf[b] * 3;
        const p = o + this.parentOf[b] * 3;
        const len = this.lengths[b];
        out[c] = out[p] + bones[bo + b * 3] * len;
        out[c + 1] = out[p + 1] + bones[bo + b * 3 + 1] * len;
        out[c + 2] = out[p + 2] + bones[bo + b * 3 + 2] * len;
      }
    }
  }
}

/**
 * Unit bone vectors of positions (frames × joints × 3) into `out` (frames × bones × 3);
 * a zero-length bone gives (0, 1, 0) so the result is always a unit vector.
 */
export function positionsToBones(skeleton: SkeletonDefinition, positions: Float32Array, frameCount: number, out: Float32Array): Float32Array {
  const J3 = skeleton.parents.length * 3;
  const B = skeleton.boneChildren.length;
  for (let f = 0; f < frameCount; f++) {
    for (let b = 0; b < B; b++) {
      const c = f * J3 + skeleton.boneChildren[b] * 3;
      const p = f * J3 + skeleton.parents[skeleton.boneChildren[b]] * 3;
      const x = positions[c] - positions[p];
      const y = positions[c + 1] - positions[p + 1];
      const z = positions[c + 2] - positions[p + 2];
      const n = Math.hypot(x, y, z);
      const o = (f * B + b) * 3;
      if (n < 1e-9) {
        out[o] = 0;
        out[o + 1] = 1;
        out[o + 2] = 0;
      } else {
        out[o] = x / n;
        out[o + 1] = y / n;
        out[o + 2] = z / n;
      }
    }
  }
  return out;
}
