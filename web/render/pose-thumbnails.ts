// Small pictures of the character in given poses (the beat editor's choices). One
// small renderer of its own draws each pose from the front and copies it into the
// caller's 2D canvases, so the main view's renderer, camera and character are untouched.
import { Color, DirectionalLight, HemisphereLight, PerspectiveCamera, Scene, SRGBColorSpace, Vector3, WebGLRenderer } from 'three';
import { CharacterAnimator } from '../character/animator.ts';
import type { Character } from '../character/character.ts';
import type { DanceMotion, SkeletonDefinition } from '../motion/types.ts';

const BACKGROUND = new Color(0x1f232b);
/** Camera distance from the hips, in units of the dancer's height above the floor. */
const DISTANCE_PER_HEIGHT = 2.2;

export class PoseThumbnails {
  private renderer: WebGLRenderer | null = null;
  private readonly scene = new Scene();
  private readonly camera = new PerspectiveCamera(32, 1, 0.05, 50);
  private readonly centre = new Vector3();
  private readonly point = new Vector3();
  private readonly left = new Vector3();
  private readonly right = new Vector3();
  private readonly look = new Vector3();

  constructor() {
    this.scene.background = BACKGROUND;
    this.scene.add(new HemisphereLight(0xdde8ff, 0x3a3228, 1.3));
    const key = new DirectionalLight(0xffffff, 1.6);
    key.position.set(1.5, 3, 2.5);
    this.scene.add(key);
  }

  /**
   * Draws `character` in each pose (joints × 3 motion metres) onto the matching canvas.
   * The character is posed here and left posed: pass one the view does not show.
   */
  draw(character: Character, skeleton: SkeletonDefinition, poses: readonly Float32Array[], canvases: readonly HTMLCanvasElement[]): void {
    if (poses.length === 0) return;
    const J3 = skeleton.jointNames.length * 3;
    const positions = new Float32Array(poses.length * J3);
    poses.forEach((p, i) => positions.set(p, i * J3));
    const fps = 1;
    const motion: DanceMotion = { skeleton, fps, positions, frameCount: poses.length, complete: true, beatTimesSeconds: new Float32Array(0), durationSeconds: poses.length, floorY: 0 };
    const animator = new CharacterAnimator(character, motion, { footLock: false });
    const renderer = this.ensureRenderer(canvases[0]);
    const hips = [skeleton.jointNames.indexOf('left_hip'), skeleton.jointNames.indexOf('right_hip')];
    this.scene.add(character.object);
    try {
      poses.forEach((pose, i) => {
        const target = canvases[i];
        animator.update(i / fps, 0);
        character.object.updateMatrixWorld(true);
        animator.centre(this.centre);
        // Face the dancer: forward is (left hip − right hip) × up.
        animator.retargeter.toRigWorld(pose, hips[0], this.left);
        animator.retargeter.toRigWorld(pose, hips[1], this.right);
        const lateral = this.left.sub(this.right);
        const forward = this.point.set(-lateral.z, 0, lateral.x);
        if (forward.lengthSq() < 1e-10) forward.set(0, 0, 1);
        forward.normalize();
        // The hips stand at about half the dancer's height above the floor.
        const height = Math.max(0.5, 2 * this.centre.y);
        this.look.set(this.centre.x, height * 0.5, this.centre.z);
        this.camera.position.copy(this.look).addScaledVector(forward, height * DISTANCE_PER_HEIGHT);
        this.camera.position.y += height * 0.1;
        this.camera.lookAt(this.look);
        renderer.render(this.scene, this.camera);
        const g = target.getContext('2d');
        if (!g) return;
        g.clearRect(0, 0, target.width, target.height);
        g.drawImage(renderer.domElement, 0, 0, target.width, target.height);
      });
    } finally {
      this.scene.remove(character.object);
    }
  }

  dispose(): void {
    this.renderer?.dispose();
    this.renderer = null;
  }

  private ensureRenderer(like: HTMLCanvasElement): WebGLRenderer {
    if (!this.renderer) {
      this.renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
      this.renderer.outputColorSpace = SRGBColorSpace;
    }
    if (this.renderer.domElement.width !== like.width || this.renderer.domElement.height !== like.height) {
      this.renderer.setPixelRatio(1);
      this.renderer.setSize(like.width, like.height, false);
      this.camera.aspect = like.width / like.height;
      this.camera.updateProjectionMatrix();
    }
    return this.renderer;
  }
}
