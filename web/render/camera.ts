// Camera modes: orbit (the user drags round a fixed centre) and follow (the centre
// tracks the dancer, keeping the user's orbit angle and distance).
import { Vector3, type PerspectiveCamera } from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

export type CameraMode = 'orbit' | 'follow';
export const CAMERA_MODES: readonly CameraMode[] = Object.freeze(['orbit', 'follow']);

/** Seconds for the follow camera to close most of the gap (exponential smoothing). */
const FOLLOW_TIME_CONSTANT = 0.35;

export class CameraRig {
  readonly controls: OrbitControls;
  mode: CameraMode = 'follow';
  private readonly camera: PerspectiveCamera;
  private readonly goal = new Vector3();
  private readonly step = new Vector3();

  constructor(camera: PerspectiveCamera, element: HTMLElement) {
    this.camera = camera;
    this.controls = new OrbitControls(camera, element);
    this.controls.enableDamping = true;
    this.controls.minDistance = 1;
    this.controls.maxDistance = 14;
    this.controls.maxPolarAngle = Math.PI * 0.495; // stay above the floor
    this.controls.target.set(0, 0.95, 0);
    this.controls.update();
  }

  setMode(mode: CameraMode): void {
    if (!CAMERA_MODES.includes(mode)) throw new Error(`Unknown camera mode "${String(mode)}". Should be one of: ${CAMERA_MODES.join(', ')}`);
    this.mode = mode;
  }

  /** Frames the dancer: centre on `focus` now (a new song or character). */
  frame(focus: Vector3): void {
    this.step.subVectors(focus, this.controls.target);
    this.controls.target.add(this.step);
    this.camera.position.add(this.step);
    this.controls.update();
  }

  /** Per frame: `focus` is where the dancer is (chest height); `deltaSeconds` of wall time. */
  update(focus: Vector3, deltaSeconds: number): void {
    if (this.mode === 'follow') {
      this.goal.copy(focus);
      const k = 1 - Math.exp(-Math.max(deltaSeconds, 0) / FOLLOW_TIME_CONSTANT);
      this.step.subVectors(this.goal, this.controls.target).multiplyScalar(k);
      this.controls.target.add(this.step);
      this.camera.position.add(this.step);
    }
    this.controls.update(deltaSeconds);
  }

  dispose(): void {
    this.controls.dispose();
  }
}
