// Skinned body parts built as lathe-like tubes: rings of an elliptical cross-section
// along an axis, closed at both ends, each vertex weighted to up to four bones.
import { BufferAttribute, BufferGeometry, Color, Vector3 } from 'three';

/** One ring: axial position (metres along the axis) and the two radii. */
export interface ProfileRing {
  readonly x: number;
  readonly ru: number;
  readonly rv: number;
}

/** Bone weights of a vertex: [bone index, weight] pairs, normalized later. */
export type Weights = readonly (readonly [number, number])[];

export interface BodyPart {
  origin: Vector3;
  /** Unit axis along which the profile runs, and the two cross-section axes. */
  axis: Vector3;
  u: Vector3;
  v: Vector3;
  profile: readonly ProfileRing[];
  /** Weights by axial position and the vertex position (world, rest pose). */
  weights: (x: number, position: Vector3) => Weights;
  color: (x: number, position: Vector3) => Color;
}

/** A part's frame from its axis and a hint for u: (u, v, axis) right-handed, as the winding expects. */
export function partFrame(axis: Vector3, uHint: Vector3): { axis: Vector3; u: Vector3; v: Vector3 } {
  const a = axis.clone().normalize();
  const u = uHint.clone().addScaledVector(a, -uHint.dot(a)).normalize();
  return { axis: a, u, v: new Vector3().crossVectors(a, u) };
}

/** Profile of a capsule from 0 to `length`, radii tapering r0 → r1, rounded ends. */
export function capsuleProfile(length: number, r0: [number, number], r1: [number, number], rings = 10, capRings = 5): ProfileRing[] {
  const out: ProfileRing[] = [];
  for (let i = 0; i <= capRings; i++) {
    const theta = (i / capRings) * (Math.PI / 2);
    out.push({ x: -Math.cos(theta) * r0[0] * 0.8, ru: Math.sin(theta) * r0[0], rv: Math.sin(theta) * r0[1] });
  }
  for (let i = 1; i < rings; i++) {
    const t = i / rings;
    const s = t * t * (3 - 2 * t); // ease the taper so muscles look rounded, not conical
    out.push({ x: t * length, ru: r0[0] + (r1[0] - r0[0]) * s, rv: r0[1] + (r1[1] - r0[1]) * s });
  }
  for (let i = capRings; i >= 0; i--) {
    const theta = (i / capRings) * (Math.PI / 2);
    out.push({ x: length + Math.cos(theta) * r1[0] * 0.8, ru: Math.sin(theta) * r1[0], rv: Math.sin(theta) * r1[1] });
  }
  return out;
}

/** Profile of an ellipsoid with semi-axes a (along the axis), b, c, centred at x = a. */
export function ellipsoidProfile(a: number, b: number, c: number, rings = 14): ProfileRing[] {
  const out: ProfileRing[] = [];
  for (let i = 0; i <= rings; i++) {
    const theta = (i / rings) * Math.PI;
    out.push({ x: a - Math.cos(theta) * a, ru: Math.sin(theta) * b, rv: Math.sin(theta) * c });
  }
  return out;
}

/** Builds and merges the parts into one skinned geometry (position, normal, color, skin). */
export function buildBodyGeometry(parts: readonly BodyPart[], segments = 20): BufferGeometry {
  const positions: number[] = [];
  const colors: number[] = [];
  const skinIndex: number[] = [];
  const skinWeight: number[] = [];
  const index: number[] = [];
  const p = new Vector3();
  for (const part of parts) {
    const base = positions.length / 3;
    const rings = part.profile;
    for (let r = 0; r < rings.length; r++) {
      const ring = rings[r];
      for (let s = 0; s < segments; s++) {
        const phi = (s / segments) * Math.PI * 2;
        p.copy(part.origin)
          .addScaledVector(part.axis, ring.x)
          .addScaledVector(part.u, Math.cos(phi) * ring.ru)
          .addScaledVector(part.v, Math.sin(phi) * ring.rv);
        positions.push(p.x, p.y, p.z);
        const c = part.color(ring.x, p);
        colors.push(c.r, c.g, c.b);
        const w = normalizedWeights(part.weights(ring.x, p));
        skinIndex.push(...w.indices);
        skinWeight.push(...w.weights);
      }
    }
    for (let r = 0; r < rings.length - 1; r++) {
      for (let s = 0; s < segments; s++) {
        const a = base + r * segments + s;
        const b = base + r * segments + ((s + 1) % segments);
        const c = a + segments;
        const d = b + segments;
        index.push(a, b, c, b, d, c); // outward for a right-handed (u, v, axis)
      }
    }
  }
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(new Float32Array(positions), 3));
  geometry.setAttribute('color', new BufferAttribute(new Float32Array(colors), 3));
  geometry.setAttribute('skinIndex', new BufferAttribute(new Uint16Array(skinIndex), 4));
  geometry.setAttribute('skinWeight', new BufferAttribute(new Float32Array(skinWeight), 4));
  geometry.setIndex(index);
  // Rings share their vertices all round, so area-weighted normals are smooth everywhere.
  geometry.computeVertexNormals();
  return geometry;
}

function normalizedWeights(pairs: Weights): { indices: number[]; weights: number[] } {
  const sorted = [...pairs].filter(([, w]) => w > 0).sort((a, b) => b[1] - a[1]).slice(0, 4);
  const total = sorted.reduce((sum, [, w]) => sum + w, 0);
  const indices = [0, 0, 0, 0];
  const weights = [0, 0, 0, 0];
  sorted.forEach(([bone, w], i) => {
    indices[i] = bone;
    weights[i] = w / total;
  });
  return { indices, weights };
}
