// The rig's soles on the stage floor (world y = 0). The motion stands on its own floor
// (the engine grounds every frame), but a rig's feet are not the motion's: the default
// character's toe bone sits 3 cm higher above its ankle than the data's toe point does,
// so a rig placed by its hips alone hovered 3–6 cm over the floor and its shadow. Each
// frame, after retargeting, the rig is lowered or lifted so that its lowest sole point
// is as high above the floor as the motion's lowest foot point (0 on nearly every frame). Sole points: at rest, the floor under each ankle and each toe bone,
// carried by those bones, so a raised heel or raised toes keep the other end down.
import { Vector3, type Object3D } from 'three';
import type { HumanoidRig } from './humanoid.ts';

const world = new Vector3();

export class SoleGrounding {
  private readonly points: { bone: Object3D; local: Vector3 }[] = [];

  /** The rig must be in its rest pose; `restFloorY`: where its floor is then (world y). */
  constructor(private readonly rig: HumanoidRig, restFloorY: number) {
    const b = rig.bones;
    for (const bone of [b.leftFoot, b.rightFoot, b.leftToes, b.rightToes]) {
      if (!bone) continue;
      bone.getWorldPosition(world);
      world.y = restFloorY;
      this.points.push({ bone, local: bone.worldToLocal(world.clone()) });
    }
  }

  /** Height of the lowest sole point now, world metres (0 = on the floor). */
  lowest(): number {
    let y = Infinity;
    for (const { bone, local } of this.points) y = Math.min(y, bone.localToWorld(world.copy(local)).y);
    return y;
  }

  /**
   * Moves the rig (its hips) vertically so its lowest sole point is `heightMetres` above
   * the floor: where the motion's own lowest foot is (0 when it stands on its floor).
   */
  apply(heightMetres = 0): void {
    const lift = heightMetres - this.lowest();
    if (!Number.isFinite(lift) || Math.abs(lift) < 1e-6) return;
    const hips = this.rig.bones.hips;
    hips.getWorldPosition(world);
    world.y += lift;
    if (hips.parent) hips.parent.worldToLocal(world);
    hips.position.copy(world);
    hips.updateMatrixWorld(true);
  }
}
