// The page's 3D view over web/render's DanceView and web/character: the default
// character, the stick figure, a rig the user drops, the orbit/follow camera, and what
// the exports need (the rig to bake into a GLB, the camera for 2D keypoints).
import { Matrix4, Vector3 } from 'three';
import { CharacterAnimator } from '../character/animator.ts';
import type { Character } from '../character/character.ts';
import { createDefaultCharacter } from '../character/default-character.ts';
import { loadCharacterFile } from '../character/load.ts';
import type { KeypointCamera } from '../export/keypoints.ts';
import type { DanceMotion, SkeletonDefinition } from '../motion/types.ts';
import { DanceView, type DrawnPose } from '../render/dance-view.ts';
import { PoseThumbnails } from '../render/pose-thumbnails.ts';
import type { CameraMode, CharacterChoice, DanceStage, ExportRig, KeypointView } from './services.ts';

const viewProjection = new Matrix4();

export class DanceViewStage implements DanceStage {
  readonly canvas: HTMLCanvasElement;
  private readonly view: DanceView;
  private defaultCharacter: Character;
  private defaultSkeleton: SkeletonDefinition | null = null;
  private userRig: Character | null = null;
  private userRigFile: File | null = null;
  private choice: CharacterChoice = 'default';
  private cameraMode: CameraMode = 'follow';
  private motion: DanceMotion | null = null;
  private lastTimeSeconds = 0;
  private lastWallMs: number | null = null;
  private readonly lastCameraPosition = new Vector3();
  private onChange: () => void = () => undefined;
  private readonly thumbnails = new PoseThumbnails();
  /** The copy of the character the thumbnails pose, and what it is a copy of. */
  private thumbnailCharacter: { character: Character; of: File | SkeletonDefinition } | null = null;

  constructor() {
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'stage-canvas';
    this.view = new DanceView(this.canvas);
    this.defaultCharacter = createDefaultCharacter();
    this.view.setCharacter(this.defaultCharacter);
    this.view.camera.controls.addEventListener('change', () => this.onChange());
    new ResizeObserver(() => this.onChange()).observe(this.canvas);
  }

  setChangeListener(listener: () => void): void {
    this.onChange = listener;
  }

  setMotion(motion: DanceMotion | null): void {
    this.motion = motion;
    if (motion) this.buildDefaultFor(motion.skeleton);
    this.view.setMotion(motion);
    this.lastWallMs = null;
  }

  prepareSkeleton(skeleton: SkeletonDefinition): void {
    if (this.buildDefaultFor(skeleton)) this.onChange();
  }

  /** The default dancer is built to a skeleton's proportions, once per skeleton; true if it was now. */
  private buildDefaultFor(skeleton: SkeletonDefinition): boolean {
    if (skeleton === this.defaultSkeleton) return false;
    const old = this.defaultCharacter;
    this.defaultSkeleton = skeleton;
    this.defaultCharacter = createDefaultCharacter(skeleton);
    if (this.choice !== 'rig') this.view.setCharacter(this.defaultCharacter);
    old.dispose();
    return true;
  }

  renderAt(timeSeconds: number): void {
    const now = performance.now();
    const deltaSeconds = this.lastWallMs === null ? 0 : Math.min(0.25, (now - this.lastWallMs) / 1000);
    this.lastWallMs = now;
    this.lastTimeSeconds = timeSeconds;
    this.view.resize();
    this.view.renderAt(timeSeconds, deltaSeconds);
    // The follow camera eases towards the dancer: keep drawing until it has arrived, so a
    // paused view always comes to rest on the same picture for the same time.
    const position = this.view.stage.camera.position;
    if (position.distanceToSquared(this.lastCameraPosition) > 1e-12) this.onChange();
    this.lastCameraPosition.copy(position);
  }

  /** The pose on screen now (world joint positions of the frame last drawn), or null. */
  drawnPose(): DrawnPose | null {
    return this.view.drawnPose();
  }

  setCameraMode(mode: CameraMode): void {
    this.cameraMode = mode;
    this.view.setCameraMode(mode);
  }

  setCharacter(choice: CharacterChoice): void {
    const character = choice === 'rig' && this.userRig ? this.userRig : this.defaultCharacter;
    this.choice = choice === 'rig' && !this.userRig ? 'default' : choice;
    this.view.setCharacter(character);
    this.view.setStickFigure(choice === 'stick');
  }

  async loadRig(file: File): Promise<string> {
    const character = await loadCharacterFile(file);
    const old = this.userRig;
    this.userRig = character;
    this.userRigFile = file;
    if (this.choice === 'rig' || old === null) this.view.setCharacter(character);
    old?.dispose();
    this.choice = 'rig';
    this.view.setStickFigure(false);
    return character.name || file.name;
  }

  async exportRig(): Promise<ExportRig> {
    const { animator, character } = await this.exportAnimator();
    return {
      root: character.object,
      poseAt: (t) => {
        animator.update(t, 0);
        character.object.updateMatrixWorld(true);
      },
      dispose: () => character.dispose(),
    };
  }

  async keypointView(): Promise<KeypointView> {
    const camera = this.view.stage.camera;
    camera.updateMatrixWorld();
    viewProjection.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
    const { animator, character } = await this.exportAnimator();
    character.dispose(); // only the retargeter's scale and floor are needed
    const retargeter = animator.retargeter;
    animator.update(this.lastTimeSeconds, 0);
    const centre = animator.centre(new Vector3());
    const names = animator.motion.skeleton.jointNames;
    const point = new Vector3();
    return {
      camera: {
        viewProjection: Array.from(viewProjection.elements),
        position: [camera.position.x, camera.position.y, camera.position.z],
        widthPx: Math.round(this.canvas.clientWidth || this.canvas.width),
        heightPx: Math.round(this.canvas.clientHeight || this.canvas.height),
      },
      motionToWorld: (pose) => {
        for (let j = 0; j < pose.length / 3; j++) retargeter.toRigWorld(pose, j, point).toArray(pose, j * 3);
      },
      followCentre: this.cameraMode === 'follow' ? [centre.x, centre.y, centre.z] : null,
      centreJoints: [names.indexOf('left_hip'), names.indexOf('right_hip')],
    };
  }

  async drawPoses(poses: readonly Float32Array[], canvases: readonly HTMLCanvasElement[]): Promise<void> {
    const skeleton = this.motion?.skeleton;
    if (!skeleton) return;
    const of = this.choice === 'rig' && this.userRigFile ? this.userRigFile : skeleton;
    if (this.thumbnailCharacter?.of !== of) {
      this.thumbnailCharacter?.character.dispose();
      this.thumbnailCharacter = null;
      const character = of instanceof File ? await loadCharacterFile(of) : createDefaultCharacter(skeleton);
      this.thumbnailCharacter = { character, of };
    }
    this.thumbnails.draw(this.thumbnailCharacter.character, skeleton, poses, canvases);
  }

  /**
   * A fresh copy of the character on screen, with its own animator: a retargeter takes
   * the rig's pose at construction as its rest pose, so it must never be built on the
   * character the view is already animating. The caller disposes the character.
   */
  private async exportAnimator(): Promise<{ animator: CharacterAnimator; character: Character }> {
    const motion = this.motion;
    if (!motion || motion.frameCount < 1) throw new Error('There is no dance to export yet.');
    // The stick figure has no mesh of its own: its GLB is the default dancer's.
    const character = this.choice === 'rig' && this.userRigFile
      ? await loadCharacterFile(this.userRigFile)
      : createDefaultCharacter(motion.skeleton);
    return { animator: new CharacterAnimator(character, motion), character };
  }

  dispose(): void {
    this.thumbnails.dispose();
    this.thumbnailCharacter?.character.dispose();
    this.view.dispose();
    this.defaultCharacter.dispose();
    this.userRig?.dispose();
  }
}
