// A rig's rest pose, recorded the first time it is retargeted, so any later retargeter
// or animator measures the rig as it was loaded, not as the last dance left it.
import type { Object3D, Quaternion, Vector3 } from 'three';

/** Local transforms of every node under a rig's hips, as first seen (its rest pose). */
const restPoses = new WeakMap<Object3D, { object: Object3D; position: Vector3; quaternion: Quaternion }[]>();

/** Puts a rig back in its rest pose (recorded the first time a retargeter meets it). */
export function restoreRestPose(hips: Object3D): void {
  const saved = restPoses.get(hips);
  if (!saved) {
    const list: { object: Object3D; position: Vector3; quaternion: Quaternion }[] = [];
    hips.traverse((o) => list.push({ object: o, position: o.position.clone(), quaternion: o.quaternion.clone() }));
    restPoses.set(hips, list);
    return;
  }
  for (const { object, position, quaternion } of saved) {
    object.position.copy(position);
    object.quaternion.copy(quaternion);
  }
  hips.updateMatrixWorld(true);
}

