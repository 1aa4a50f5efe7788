// Orthonormal frames from an aim and a hint, the retargeter's building block.
import { Matrix4, type Quaternion, Vector3 } from 'three';

const m4 = new Matrix4();
const frameX = new Vector3();
const frameY = new Vector3();
const frameZ = new Vector3();

/** Rotation of the frame (x = aim, z = hint made orthogonal, y = z × x). */
export function frameRotation(aim: Vector3, hint: Vector3, out: Quaternion): Quaternion {
  frameX.copy(aim).normalize();
  frameZ.copy(hint).addScaledVector(frameX, -hint.dot(frameX));
  // Hint along the aim: any perpendicular will do (only reached on degenerate input).
  if (frameZ.lengthSq() < 1e-12) frameZ.set(frameX.y, -frameX.x, 0);
  if (frameZ.lengthSq() < 1e-12) frameZ.set(0, frameX.z, -frameX.y);
  frameZ.normalize();
  frameY.crossVectors(frameZ, frameX);
  m4.makeBasis(frameX, frameY, frameZ);
  return out.setFromRotationMatrix(m4);
}

export function smoothstep(lo: number, hi: number, x: number): number {
  const t = Math.min(Math.max((x - lo) / (hi - lo), 0), 1);
  return t * t * (3 - 2 * t);
}

