// The Export card: BVH, GLB (the character with the dance as its animation), JSON joint
// positions, OpenPose COCO-18 2D keypoints, and a WebM video with the song's audio.
// Every file is made here and saved through a blob: URL; nothing is sent anywhere.
import type { DanceMotion } from '../motion/types.ts';
import { MotionSampler } from '../motion/interpolate.ts';
import { exportDanceGlb } from '../export/glb.ts';
import { keypointSequence } from '../export/keypoints.ts';
import { recordDanceVideo, supportedVideoType } from '../export/video.ts';
import { saveBlob, saveText } from '../export/download.ts';
import { describeError, isAbortError } from './alert.ts';
import { byId, queryAll } from './elements.ts';
import { fileStem, formatBytes } from './format.ts';
import type { DanceStage } from './services.ts';

export type ExportKind = 'bvh' | 'glb' | 'json' | 'keypoints' | 'video';

/** The motion writers of web/motion (BVH and the JSON joint-position file). */
export interface MotionWriters {
  bvh(motion: DanceMotion): string;
  json(motion: DanceMotion): string;
}

export interface ExportContext {
  readonly motion: DanceMotion;
  readonly buffer: AudioBuffer;
  readonly songName: string;
  readonly seed: number;
  readonly timeSeconds: number;
}

export interface ExportPanelOptions {
  readonly stage: DanceStage;
  readonly writers: MotionWriters;
  current(): ExportContext | null;
  pause(): void;
  setRecording(recording: boolean): void;
  onError(message: string): void;
}

/** Keys per second in the GLB and in the 2D keypoints: a video frame rate, from the 10 fps motion. */
export const EXPORT_SAMPLE_FPS = 30;

/**
 * Moves a world pose (joints × 3) by the dancer's travel since `centreNow`, which is
 * what the follow camera does: the camera keeps its offset from the dancer's centre.
 */
function followDancer(pose: Float32Array, [left, right]: readonly [number, number], centreNow: readonly [number, number, number]): void {
  for (let axis = 0; axis < 3; axis++) {
    const shift = 0.5 * (pose[left * 3 + axis] + pose[right * 3 + axis]) - centreNow[axis];
    for (let i = axis; i < pose.length; i += 3) pose[i] -= shift;
  }
}

export class ExportPanel {
  private readonly buttons: HTMLButtonElement[];
  private readonly status = byId('export-status', HTMLDivElement);
  private readonly hint = byId('export-hint', HTMLParagraphElement);
  private readonly videoLength = byId('video-length', HTMLSelectElement);
  private available = false;
  private busy: AbortController | null = null;
  private busyButton: HTMLButtonElement | null = null;
  private busyLabel = '';

  constructor(private readonly options: ExportPanelOptions) {
    this.buttons = queryAll(document, 'button[data-export]', HTMLButtonElement);
    for (const button of this.buttons) {
      button.addEventListener('click', () => {
        if (this.busy && button === this.busyButton) this.busy.abort();
        else void this.run(button.dataset.export as ExportKind, button);
      });
    }
    this.setAvailable(false);
  }

  setAvailable(available: boolean): void {
    this.available = available;
    if (!available) this.busy?.abort();
    this.refresh();
  }

  /** A short line in the export status region (read out by screen readers). */
  announce(text: string): void {
    this.status.textContent = text;
  }

  private refresh(): void {
    const videoSupported = supportedVideoType() !== null;
    for (const button of this.buttons) {
      const isBusyButton = button === this.busyButton;
      const unsupported = button.dataset.export === 'video' && !videoSupported;
      button.disabled = !this.available || unsupported || (this.busy !== null && !isBusyButton);
      if (unsupported) button.title = 'This browser cannot record WebM video; try a recent Chrome, Edge or Firefox.';
    }
    this.videoLength.disabled = !this.available || this.busy !== null;
    this.hint.hidden = this.available;
  }

  private async run(kind: ExportKind, button: HTMLButtonElement): Promise<void> {
    const context = this.options.current();
    if (!context) return;
    const controller = new AbortController();
    this.busy = controller;
    this.busyButton = button;
    this.busyLabel = button.firstChild?.textContent ?? '';
    this.refresh();
    const stem = `${fileStem(context.songName)}-dance-${context.seed}`;
    try {
      switch (kind) {
        case 'bvh':
          saveText(this.options.writers.bvh(context.motion), `${stem}.bvh`, 'text/plain');
          this.announce(`Saved ${stem}.bvh.`);
          break;
        case 'json':
          saveText(this.options.writers.json(context.motion), `${stem}.json`, 'application/json');
          this.announce(`Saved ${stem}.json.`);
          break;
        case 'keypoints':
          await this.saveKeypoints(context, `${stem}-openpose.json`);
          break;
        case 'glb':
          await this.saveGlb(context, `${stem}.glb`, controller.signal, button);
          break;
        case 'video':
          await this.saveVideo(context, `${stem}.webm`, controller.signal, button);
          break;
      }
    } catch (error) {
      if (isAbortError(error)) this.announce('Export cancelled.');
      else {
        this.announce('');
        this.options.onError(`The ${kind.toUpperCase()} export failed: ${describeError(error)}`);
      }
    } finally {
      if (button.firstChild) button.firstChild.textContent = this.busyLabel;
      this.busy = null;
      this.busyButton = null;
      this.refresh();
    }
  }

  private showBusy(button: HTMLButtonElement, text: string): void {
    if (button.firstChild) button.firstChild.textContent = text;
  }

  private async saveKeypoints(context: ExportContext, fileName: string): Promise<void> {
    const { motion } = context;
    const jointCount = motion.skeleton.jointNames.length;
    const duration = motion.frameCount / motion.fps;
    const frameCount = Math.max(1, Math.floor(duration * EXPORT_SAMPLE_FPS));
    // (frameCount × joints × 3): the same interpolation the view shows.
    const positions = new Float32Array(frameCount * jointCount * 3);
    const sampler = new MotionSampler(motion.skeleton);
    const pose = new Float32Array(jointCount * 3);
    const view = await this.options.stage.keypointView();
    for (let f = 0; f < frameCount; f++) {
      sampler.sample(motion, f / EXPORT_SAMPLE_FPS, pose);
      view.motionToWorld(pose);
      if (view.followCentre) followDancer(pose, view.centreJoints, view.followCentre);
      positions.set(pose, f * jointCount * 3);
    }
    const sequence = keypointSequence(positions, frameCount, motion.skeleton.jointNames, EXPORT_SAMPLE_FPS, view.camera);
    saveText(JSON.stringify(sequence), fileName, 'application/json');
    this.announce(`Saved ${fileName}: ${frameCount} frames at ${EXPORT_SAMPLE_FPS} fps, ${sequence.widthPx}×${sequence.heightPx} px, seen from the current camera.`);
  }

  private async saveGlb(context: ExportContext, fileName: string, signal: AbortSignal, button: HTMLButtonElement): Promise<void> {
    const rig = await this.options.stage.exportRig();
    try {
      const bytes = await exportDanceGlb({
        root: rig.root,
        durationSeconds: (context.motion.frameCount - 1) / context.motion.fps,
        sampleFps: EXPORT_SAMPLE_FPS,
        poseAt: (t) => rig.poseAt(t),
        clipName: 'dance',
        signal,
        onProgress: (f) => this.showBusy(button, `Cancel (${Math.round(f * 100)}%)`),
      });
      saveBlob(new Blob([bytes], { type: 'model/gltf-binary' }), fileName);
      this.announce(`Saved ${fileName} (${formatBytes(bytes.byteLength)}), the character with the dance as its animation.`);
    } finally {
      rig.dispose();
    }
  }

  private async saveVideo(context: ExportContext, fileName: string, signal: AbortSignal, button: HTMLButtonElement): Promise<void> {
    this.options.pause();
    const lengthSeconds = Number(this.videoLength.value);
    const whole = !(lengthSeconds > 0);
    const start = whole ? 0 : context.timeSeconds;
    const duration = whole ? context.buffer.duration : lengthSeconds;
    this.options.setRecording(true);
    this.announce('Recording in real time: keep this tab in front until it is done.');
    try {
      const blob = await recordDanceVideo({
        canvas: this.options.stage.canvas,
        audio: context.buffer,
        startSeconds: start,
        durationSeconds: duration,
        renderAt: (t) => this.options.stage.renderAt(t),
        audible: true,
        signal,
        onProgress: (f) => this.showBusy(button, `Stop recording (${Math.round(f * 100)}%)`),
      });
      saveBlob(blob, fileName);
      this.announce(`Saved ${fileName} (${formatBytes(blob.size)}).`);
    } finally {
      this.options.setRecording(false);
    }
  }
}
