// The stick-figure view: lines and spheres straight from the joint positions, drawn
// where the character stands (same scale and floor as the retargeted rig).
import {
  BufferAttribute, BufferGeometry, Group, IcosahedronGeometry, InstancedMesh, LineBasicMaterial, LineSegments,
  Matrix4, MeshStandardMaterial, Vector3,
} from 'three';
import type { SkeletonDefinition } from '../motion/types.ts';

/** Maps a motion point to world space (the retargeter's toRigWorld). */
export type MotionToWorld = (pose: Float32Array, joint: number, out: Vector3) => Vector3;

export class StickFigure {
  readonly object = new Group();
  private readonly lines: LineSegments;
  private readonly joints: InstancedMesh;
  private readonly segments: Int32Array; // (segments × 2) joint index pairs
  private readonly linePositions: Float32Array;
  private readonly point = new Vector3();
  private readonly matrix = new Matrix4();

  constructor(skeleton: SkeletonDefinition, jointRadiusMetres = 0.025) {
    this.object.name = 'StickFigure';
    const pairs: number[] = [];
    skeleton.parents.forEach((p, j) => { if (p >= 0) pairs.push(p, j); });
    this.segments = Int32Array.from(pairs);
    this.linePositions = new Float32Array(pairs.length * 3); // (segments × 2 × 3)
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(this.linePositions, 3));
    this.lines = new LineSegments(geometry, new LineBasicMaterial({ color: 0xffd166 }));
    this.lines.frustumCulled = false;
    this.joints = new InstancedMesh(
      new IcosahedronGeometry(jointRadiusMetres, 1),
      new MeshStandardMaterial({ color: 0xef476f, roughness: 0.5 }),
      skeleton.jointNames.length,
    );
    this.joints.castShadow = true;
    this.joints.frustumCulled = false;
    this.object.add(this.lines, this.joints);
  }

  /** Updates from one pose (joints × 3, motion metres). */
  update(pose: Float32Array, toWorld: MotionToWorld): void {
    const seg = this.segments;
    for (let i = 0; i < seg.length; i++) {
      toWorld(pose, seg[i], this.point).toArray(this.linePositions, i * 3);
    }
    this.lines.geometry.getAttribute('position').needsUpdate = true;
    for (let j = 0; j < this.joints.count; j++) {
      toWorld(pose, j, this.point);
      this.joints.setMatrixAt(j, this.matrix.makeTranslation(this.point.x, this.point.y, this.point.z));
    }
    this.joints.instanceMatrix.needsUpdate = true;
  }

  dispose(): void {
    this.lines.geometry.dispose();
    (this.lines.material as LineBasicMaterial).dispose();
    this.joints.geometry.dispose();
    (this.joints.material as MeshStandardMaterial).dispose();
    this.joints.dispose();
  }
}
