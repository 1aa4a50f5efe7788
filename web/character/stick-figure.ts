// The stick-figure view: lines and spheres straight from the joint positions, drawn
// where the character stands (same scale and floor as the retargeted rig).
import {
  BufferAttribute, BufferGeometry, Group, IcosahedronGeometry, InstancedMesh, LineBasicMaterial, LineSegments,
  Matrix4, MeshStandardMaterial, Vector3,
} from 'three';
import type { SkeletonDefinition } from '../motion/types.ts';

/** Maps a motion point to world space (the retargeter's toRigWorld). */
export type MotionToWorld = (pose: Float32Array, joint: number, out: Vector3) => Vector3;

/** Joints the drawing links need; without all of them the figure draws the bone tree. */
const DRAWN = ['head_a', 'head_b', 'spine', 'left_shoulder', 'right_shoulder', 'left_hip', 'right_hip'] as const;

/**
 * Links as the dataset's drawing code has them (docs/DATA.md): the head points to each
 * other, their midpoint to the neck (mid-shoulders), shoulders and spine to the neck,
 * the spine to the hips, then each arm and leg chain. Indices ≥ joints are the two
 * virtual points: joints = neck, joints + 1 = head midpoint.
 */
function drawingLinks(names: readonly string[]): number[] | null {
  const at = (name: string) => names.indexOf(name);
  if (DRAWN.some((n) => at(n) < 0)) return null;
  const neck = names.length;
  const head = names.length + 1;
  const pairs = [at('head_a'), at('head_b'), head, neck, at('left_shoulder'), neck, at('right_shoulder'), neck, at('spine'), neck,
    at('spine'), at('left_hip'), at('spine'), at('right_hip')];
  for (const side of ['left', 'right']) {
    const chain = (...joints: string[]) => {
      for (let i = 1; i < joints.length; i++) {
        const a = at(`${side}_${joints[i - 1]}`);
        const b = at(`${side}_${joints[i]}`);
        if (a >= 0 && b >= 0) pairs.push(a, b);
      }
    };
    chain('shoulder', 'elbow', 'wrist', 'hand');
    chain('hip', 'knee', 'ankle', 'heel', 'toe');
    chain('ankle', 'toe');
  }
  return pairs;
}

export class StickFigure {
  readonly object = new Group();
  private readonly lines: LineSegments;
  private readonly joints: InstancedMesh;
  private readonly segments: Int32Array; // (segments × 2) joint index pairs
  private readonly linePositions: Float32Array;
  private readonly point = new Vector3();
  private readonly matrix = new Matrix4();
  /** The pose plus the neck and head midpoint, ((joints + 2) × 3). */
  private readonly points: Float32Array;
  private readonly virtual: Int32Array; // left/right shoulder, head_a/head_b indices

  constructor(skeleton: SkeletonDefinition, jointRadiusMetres = 0.025) {
    this.object.name = 'StickFigure';
    const names = skeleton.jointNames;
    let pairs = drawingLinks(names);
    if (!pairs) {
      pairs = [];
      skeleton.parents.forEach((p, j) => { if (p >= 0) pairs!.push(p, j); });
    }
    this.points = new Float32Array((names.length + 2) * 3);
    this.virtual = Int32Array.from(['left_shoulder', 'right_shoulder', 'head_a', 'head_b'].map((n) => Math.max(names.indexOf(n), 0)));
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
    const points = this.points;
    const joints = this.joints.count;
    for (let i = 0; i < joints * 3; i++) points[i] = pose[i];
    const v = this.virtual;
    for (let c = 0; c < 3; c++) {
      points[joints * 3 + c] = (pose[v[0] * 3 + c] + pose[v[1] * 3 + c]) / 2;
      points[joints * 3 + 3 + c] = (pose[v[2] * 3 + c] + pose[v[3] * 3 + c]) / 2;
    }
    const seg = this.segments;
    for (let i = 0; i < seg.length; i++) {
      toWorld(points, seg[i], this.point).toArray(this.linePositions, i * 3);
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
