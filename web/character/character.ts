// What the app holds for a character: the object to add to the scene and its bones.
import type { Object3D } from 'three';
import type { HumanoidRig } from './humanoid.ts';

export type CharacterKind = 'default' | 'gltf' | 'vrm';

export interface Character {
  readonly name: string;
  readonly kind: CharacterKind;
  /** Add this to the scene. */
  readonly object: Object3D;
  readonly rig: HumanoidRig;
  /** Runs after each pose is applied (a VRM copies its normalized bones onto the raw ones). */
  afterPose(deltaSeconds: number): void;
  /** Frees geometries, materials and textures. */
  dispose(): void;
}

/** Disposes every geometry, material and texture under `root`. */
export function disposeObjectTree(root: Object3D): void {
  root.traverse((node) => {
    const mesh = node as Object3D & { geometry?: { dispose(): void }; material?: unknown };
    mesh.geometry?.dispose();
    const materials = Array.isArray(mesh.material) ? mesh.material : mesh.material ? [mesh.material] : [];
    for (const material of materials as Record<string, unknown>[]) {
      for (const value of Object.values(material)) {
        if (value && typeof value === 'object' && (value as { isTexture?: boolean }).isTexture) {
          (value as { dispose(): void }).dispose();
        }
      }
      (material as { dispose?: () => void }).dispose?.();
    }
  });
}
