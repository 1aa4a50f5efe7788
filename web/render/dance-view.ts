// The dance on screen: a stage, one character (or its stick figure), one motion, a clock.
// The pose of every frame comes from the clock's song time, never from frame deltas.
import { Vector3 } from 'three';
import { CharacterAnimator, type CharacterAnimatorOptions } from '../character/animator.ts';
import type { Character } from '../character/character.ts';
import { StickFigure } from '../character/stick-figure.ts';
import type { DanceMotion, Seconds } from '../motion/types.ts';
import { CameraRig, type CameraMode } from './camera.ts';
import { Stage, type StageOptions } from './stage.ts';

/** Anything that says which song time is heard now (PlaybackClock, SongPlayer.clock). */
export interface SongClock {
  readonly timeSeconds: Seconds;
}

/** The pose of the frame last drawn, in the world the camera sees. */
export interface DrawnPose {
  /** Song time the frame shows, seconds. */
  readonly timeSeconds: Seconds;
  /** Joint names in motion order (docs/ARCHITECTURE.md "Canonical skeleton"). */
  readonly jointNames: readonly string[];
  /** (joints × 3) world positions, metres, Y up, on the character's floor and scale. */
  readonly positionsMetres: Float32Array;
}

export interface DanceViewOptions extends StageOptions {
  animator?: CharacterAnimatorOptions;
}

/** Chest height above the hips for the camera's focus, metres. */
const FOCUS_ABOVE_HIPS = 0.25;

export class DanceView {
  readonly stage: Stage;
  readonly camera: CameraRig;
  private character: Character | null = null;
  private motion: DanceMotion | null = null;
  private animator: CharacterAnimator | null = null;
  private stick: StickFigure | null = null;
  private stickVisible = false;
  private clock: SongClock | null = null;
  /** Song time of the pose last drawn; null before a dance is shown. */
  private drawnTimeSeconds: Seconds | null = null;
  private frameRequest = 0;
  private lastWallTime: number | null = null;
  private readonly focus = new Vector3();
  private readonly resizeObserver: ResizeObserver | null;
  private readonly options: DanceViewOptions;
  private disposed = false;
  private readonly sizePx = [0, 0];
  /** The current animator's motion → world mapping, made once (no closure per frame). */
  private readonly toRigWorld = (pose: Float32Array, joint: number, out: Vector3): Vector3 =>
    this.animator ? this.animator.retargeter.toRigWorld(pose, joint, out) : out.fromArray(pose, joint * 3);

  constructor(readonly canvas: HTMLCanvasElement, options: DanceViewOptions = {}) {
    this.options = options;
    this.stage = new Stage(canvas, options);
    this.camera = new CameraRig(this.stage.camera, canvas);
    this.resize();
    this.resizeObserver = typeof ResizeObserver === 'undefined' ? null : new ResizeObserver(() => this.resize());
    this.resizeObserver?.observe(canvas);
  }

  /** Shows `character` (the caller keeps ownership and disposes it). */
  setCharacter(character: Character): void {
    if (this.character) this.stage.scene.remove(this.character.object);
    this.character = character;
    this.stage.scene.add(character.object);
    character.object.visible = !this.stickVisible;
    this.rebuildAnimator();
  }

  /** The motion to show; it may still be streaming (it needs one frame to start). */
  setMotion(motion: DanceMotion | null): void {
    this.motion = motion;
    if (this.stick) {
      this.stage.scene.remove(this.stick.object);
      this.stick.dispose();
      this.stick = null;
    }
    if (motion) {
      this.stick = new StickFigure(motion.skeleton);
      this.stick.object.visible = this.stickVisible;
      this.stage.scene.add(this.stick.object);
    }
    this.rebuildAnimator();
  }

  setClock(clock: SongClock | null): void {
    this.clock = clock;
  }

  setStickFigure(visible: boolean): void {
    this.stickVisible = visible;
    if (this.character) this.character.object.visible = !visible;
    if (this.stick) this.stick.object.visible = visible;
  }

  get stickFigureVisible(): boolean {
    return this.stickVisible;
  }

  setCameraMode(mode: CameraMode): void {
    this.camera.setMode(mode);
  }

  /** Poses and draws the frame for song time `timeSeconds` (tests call this directly). */
  renderAt(timeSeconds: Seconds, wallDeltaSeconds = 0): void {
    if (this.disposed) return;
    if (!this.animator) this.rebuildAnimator();
    const animator = this.animator;
    if (animator) {
      animator.update(timeSeconds, wallDeltaSeconds);
      this.drawnTimeSeconds = timeSeconds;
      animator.centre(this.focus);
      this.stick?.update(animator.pose, this.toRigWorld);
      this.stage.followLight(this.focus);
      this.focus.y += FOCUS_ABOVE_HIPS;
    } else {
      this.drawnTimeSeconds = null;
      this.focus.set(0, 0.95, 0);
    }
    this.camera.update(this.focus, wallDeltaSeconds);
    this.stage.render();
  }

  /**
   * A copy of the pose last drawn (what the viewer sees now), or null while no dance is
   * drawn: for pages that place things at the dancer's joints, and tests that check motion.
   */
  drawnPose(): DrawnPose | null {
    const animator = this.animator;
    if (!animator || this.drawnTimeSeconds === null) return null;
    const joints = animator.motion.skeleton.jointNames.length;
    const positionsMetres = new Float32Array(joints * 3);
    const point = new Vector3();
    for (let j = 0; j < joints; j++) this.toRigWorld(animator.pose, j, point).toArray(positionsMetres, j * 3);
    return { timeSeconds: this.drawnTimeSeconds, jointNames: animator.motion.skeleton.jointNames, positionsMetres };
  }

  /** Runs the display loop: each frame reads the clock (no clock: holds time 0). */
  start(): void {
    if (this.frameRequest || this.disposed) return;
    const loop = (wallMs: number) => {
      const delta = this.lastWallTime === null ? 0 : (wallMs - this.lastWallTime) / 1000;
      this.lastWallTime = wallMs;
      this.renderAt(this.clock?.timeSeconds ?? 0, delta);
      this.frameRequest = requestAnimationFrame(loop);
    };
    this.frameRequest = requestAnimationFrame(loop);
  }

  stop(): void {
    if (this.frameRequest) cancelAnimationFrame(this.frameRequest);
    this.frameRequest = 0;
    this.lastWallTime = null;
  }

  /** Follows the canvas's CSS size (cheap when unchanged: call it as often as you like). */
  resize(): void {
    // Before layout (not in the document yet) the attribute size stands in, once.
    const laidOut = this.canvas.clientWidth > 0 && this.canvas.clientHeight > 0;
    if (!laidOut && this.sizePx[0] > 0) return;
    const width = laidOut ? this.canvas.clientWidth : this.canvas.width;
    const height = laidOut ? this.canvas.clientHeight : this.canvas.height;
    if (width <= 0 || height <= 0 || (width === this.sizePx[0] && height === this.sizePx[1])) return;
    this.sizePx[0] = width;
    this.sizePx[1] = height;
    this.stage.setSize(width, height);
  }

  /** Frees the stage and the stick figure; the character stays the caller's to dispose. */
  dispose(): void {
    this.stop();
    this.disposed = true;
    this.resizeObserver?.disconnect();
    if (this.character) this.stage.scene.remove(this.character.object);
    this.stick?.dispose();
    this.camera.dispose();
    this.stage.dispose();
  }

  private rebuildAnimator(): void {
    const hadAnimator = this.animator !== null;
    this.animator = null;
    this.drawnTimeSeconds = null;
    if (!this.character || !this.motion || this.motion.frameCount < 1) return;
    this.animator = new CharacterAnimator(this.character, this.motion, this.options.animator);
    this.animator.update(this.clock?.timeSeconds ?? 0);
    if (!hadAnimator) this.camera.frame(this.animator.centre(this.focus).setY(this.focus.y + FOCUS_ABOVE_HIPS));
  }
}
