// Harness for the character and render modules: the default dancer on a procedural
// dance, driven at explicit song times; browser tests call window.characterHarness.
import { Group, Vector3 } from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { createDefaultCharacter } from '../character/default-character.ts';
import { loadCharacterFromBytes } from '../character/load.ts';
import { Retargeter, motionLegLength } from '../character/retarget.ts';
import type { Character } from '../character/character.ts';
import { findMixamoRig, type HumanoidRig } from '../character/humanoid.ts';
import { DanceView } from '../render/dance-view.ts';
import { PlaybackClock } from '../playback/clock.ts';
import { SongPlayer } from '../playback/song-player.ts';
import { proceduralDance, randomPoses } from '../../tests/helpers/dance-motion.ts';
import { buildMixamoFixture } from '../../tests/helpers/mixamo-rig.ts';
import { boneDirectionErrors } from '../../tests/helpers/rig-accuracy.ts';
import { addVrmExtension } from '../../tests/helpers/vrm-fixture.ts';

const canvas = document.getElementById('stage') as HTMLCanvasElement;
const status = document.getElementById('status') as HTMLElement;
const motion = proceduralDance({ frames: 200, tempoBpm: 120 });
const view = new DanceView(canvas, { preserveDrawingBuffer: true, pixelRatio: 1 });
let character: Character = createDefaultCharacter(motion.skeleton);
view.setCharacter(character);
view.setMotion(motion);
view.setCameraMode('orbit');

/** Pixels of the canvas now, RGBA. */
function pixels(): Uint8ClampedArray {
  const copy = document.createElement('canvas');
  copy.width = canvas.width;
  copy.height = canvas.height;
  const ctx = copy.getContext('2d');
  if (!ctx) throw new Error('no 2D context');
  ctx.drawImage(canvas, 0, 0);
  return ctx.getImageData(0, 0, copy.width, copy.height).data;
}

function differingFraction(a: Uint8ClampedArray, b: Uint8ClampedArray): number {
  let differing = 0;
  for (let i = 0; i < a.length; i += 4) {
    if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > 24) differing++;
  }
  return differing / (a.length / 4);
}

const snapshots = new Map<string, Uint8ClampedArray>();

/**
 * Retargets random poses onto `target` and returns the worst FK direction error, degrees,
 * measured on `measured` (for a VRM: its raw, skinned bones, posed by vrm.update()).
 */
function worstDirectionError(target: Character, measured: HumanoidRig = target.rig, skip: readonly string[] = []): number {
  const poses = randomPoses(40, 21);
  const stride = poses.skeleton.jointNames.length * 3;
  const pose = (k: number) => poses.positions.subarray(k * stride, (k + 1) * stride);
  const retargeter = new Retargeter(target.rig, poses.skeleton, motionLegLength(poses.skeleton, pose(0)));
  let worst = 0;
  for (let k = 0; k < poses.frameCount; k++) {
    retargeter.apply(pose(k));
    target.afterPose(0);
    target.object.updateMatrixWorld(true);
    for (const e of boneDirectionErrors(measured, poses.skeleton, pose(k))) if (!skip.includes(e.name)) worst = Math.max(worst, e.degrees);
  }
  return worst;
}

/** The Mixamo fixture as a GLB; `unitsScale` 100 makes it a rig in centimetres with no scaling node. */
async function fixtureGlb(unitsScale = 1): Promise<ArrayBuffer> {
  const { root } = buildMixamoFixture({ prefix: 'mixamorig:', armatureScale: 0.01, withMesh: true });
  if (unitsScale !== 1) {
    // Bake the scale into the exported node, as an exporter writing centimetres would.
    const units = new Group();
    units.scale.setScalar(unitsScale);
    units.add(root);
    const result = await new GLTFExporter().parseAsync(units, { binary: true });
    if (!(result instanceof ArrayBuffer)) throw new Error('GLTFExporter returned JSON, expected GLB');
    return result;
  }
  const result = await new GLTFExporter().parseAsync(root, { binary: true });
  if (!(result instanceof ArrayBuffer)) throw new Error('GLTFExporter returned JSON, expected GLB');
  return result;
}

const harness = {
  motionDurationSeconds: motion.durationSeconds,
  /** Modules for tests that drive them directly in the page. */
  modules: { SongPlayer },
  /** Renders song time `t` and keeps its pixels under `name`. */
  renderAt(t: number, name?: string): void {
    view.renderAt(t, 0);
    if (name) snapshots.set(name, pixels());
  },
  /** Renders song time `t`; the world position of every bone of the character shown, metres. */
  bonePositionsAt(t: number): number[] {
    view.renderAt(t, 0);
    character.object.updateMatrixWorld(true);
    const out: number[] = [];
    const point = new Vector3();
    character.object.traverse((node) => {
      if ((node as { isBone?: boolean }).isBone) out.push(...node.getWorldPosition(point).toArray());
    });
    return out;
  },
  differingFraction(a: string, b: string): number {
    const pa = snapshots.get(a);
    const pb = snapshots.get(b);
    if (!pa || !pb) throw new Error(`no snapshot ${pa ? b : a}`);
    return differingFraction(pa, pb);
  },
  /** Share of the frame the dancer (and its shadow) covers at time t. */
  characterCoverage(t: number): number {
    const stick = view.stickFigureVisible;
    view.setStickFigure(false);
    character.object.visible = false;
    view.renderAt(t, 0);
    const empty = pixels();
    view.setStickFigure(stick); // shows again whichever of the two was on
    view.renderAt(t, 0);
    return differingFraction(empty, pixels());
  },
  setStickFigure(visible: boolean): void {
    view.setStickFigure(visible);
  },
  /**
   * Runs a PlaybackClock on a real AudioContext until its time has advanced 50 ms (or 600
   * frames passed): returns (context time, song time) pairs seen in animation frames.
   */
  async audioClockTimes(): Promise<{ startedAt: number; pairs: [number, number][] }> {
    const context = new AudioContext();
    await context.resume();
    const clock = new PlaybackClock(context, { compensateLatency: false });
    const startedAt = context.currentTime;
    clock.play(startedAt);
    const pairs: [number, number][] = [];
    await new Promise<void>((resolve) => {
      const step = () => {
        pairs.push([context.currentTime, clock.timeSeconds]);
        if (context.currentTime - startedAt > 0.05 || pairs.length >= 600) resolve();
        else requestAnimationFrame(step);
      };
      requestAnimationFrame(step);
    });
    await context.close();
    return { startedAt, pairs };
  },
  /** Exports the Mixamo fixture to GLB and loads it back as a user would drop it. */
  async glbRoundTrip(unitsScale = 1): Promise<{ name: string; kind: string; worstDegrees: number; hipsY: number }> {
    const loaded = await loadCharacterFromBytes(await fixtureGlb(unitsScale), 'fixture.glb');
    const worstDegrees = worstDirectionError(loaded);
    const hipsY = loaded.rig.bones.hips.getWorldPosition(new Vector3()).y;
    loaded.dispose();
    return { name: loaded.name, kind: loaded.kind, worstDegrees, hipsY };
  },
  async vrmRoundTrip(version: 0 | 1 = 1): Promise<{ name: string; kind: string; worstDegrees: number }> {
    const loaded = await loadCharacterFromBytes(addVrmExtension(await fixtureGlb(), 'Fixture dancer', version), 'fixture.vrm');
    // The raw bones keep the file's Mixamo names; the retargeter drives the normalized ones.
    const raw = findMixamoRig(loaded.object);
    if (raw.bones.hips === loaded.rig.bones.hips) throw new Error('expected separate normalized bones');
    // VRM has no head-end bone, so the head is aimed like the neck: its raw end bone is not checked.
    const worstDegrees = worstDirectionError(loaded, raw, ['head']);
    loaded.dispose();
    return { name: loaded.name, kind: loaded.kind, worstDegrees };
  },
  /** Loads the given bytes; the error message if it fails. */
  async loadError(bytes: number[], fileName: string): Promise<string> {
    try {
      (await loadCharacterFromBytes(new Uint8Array(bytes).buffer, fileName)).dispose();
      return '';
    } catch (error) {
      return error instanceof Error ? `${error.name}: ${error.message}` : String(error);
    }
  },
  /**
   * Streams the dance as generation would: no frames, then 30, then all. Returns the
   * dancer's coverage at each step (0 while there is nothing to show is fine).
   */
  streaming(): number[] {
    const streamed = { ...motion, frameCount: 0, complete: false };
    view.setMotion(streamed);
    const coverage = [harness.characterCoverage(1.0)];
    streamed.frameCount = 30;
    coverage.push(harness.characterCoverage(1.0), harness.characterCoverage(5.0));
    streamed.frameCount = motion.frameCount;
    streamed.complete = true;
    coverage.push(harness.characterCoverage(5.0));
    view.setMotion(motion);
    return coverage;
  },
  /** Shows another motion (e.g. a real sequence, for a visual check), on a dancer built for it. */
  useMotion(other: { fps: number; positions: number[]; skeleton: { jointNames: string[]; parents: number[]; boneChildren: number[]; boneLengthsMetres: number[] } }): void {
    const frameCount = other.positions.length / (other.skeleton.jointNames.length * 3);
    const next = createDefaultCharacter(other.skeleton);
    view.setCharacter(next);
    character.dispose();
    character = next;
    view.setMotion({
      skeleton: other.skeleton, fps: other.fps, positions: Float32Array.from(other.positions), frameCount, complete: true,
      beatTimesSeconds: new Float32Array(0), durationSeconds: frameCount / other.fps,
    });
  },
  /**
   * Switches the camera mode and plays `seconds` of wall time from song time `t` in steps
   * of `stepSeconds` (the follow smoothing is exponential in time, so coarse steps are fair
   * and keep software rendering quick); returns the orbit centre.
   */
  cameraAfter(mode: 'orbit' | 'follow', t: number, seconds: number, stepSeconds = 0.1): [number, number, number] {
    view.setCameraMode(mode);
    for (let s = 0; s < seconds; s += stepSeconds) view.renderAt(t + s, stepSeconds);
    const target = view.camera.controls.target;
    return [target.x, target.y, target.z];
  },
  /** Rebuilds the default dancer for another skeleton (e.g. public/models/spec.json's). */
  useSkeleton(skeleton: { jointNames: string[]; parents: number[]; boneChildren: number[]; boneLengthsMetres: number[] }): void {
    const next = createDefaultCharacter(skeleton);
    view.setCharacter(next);
    character.dispose();
    character = next;
  },
  /** Camera at `distance` metres from the dancer's chest, for a closer look. */
  lookFrom(x: number, y: number, z: number): void {
    const camera = view.stage.camera;
    const target = view.camera.controls.target;
    camera.position.set(target.x + x, target.y + y, target.z + z);
    view.camera.controls.update();
  },
  /** What the harness's view draws with (software-gl.ts picks it where not given). */
  stageQuality(): { antialias: boolean; shadowMapSize: number; pixelRatio: number; renderer: string } {
    const gl = view.stage.renderer.getContext();
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    return { ...view.stage.quality, renderer: String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER)) };
  },
  /**
   * Milliseconds to draw each of `frames` frames of the dance (song times 0.1 s apart) on a
   * 870 × 518 CSS-pixel view with these stage options (what the stage picks where not given), each until the GPU is done (one pixel read
   * back): what a frame costs the machine, software rasterizer included.
   */
  frameCosts(options: { antialias?: boolean; shadowMapSize?: number; pixelRatio?: number }, frames: number): { costs: number[]; quality: { antialias: boolean; shadowMapSize: number; pixelRatio: number } } {
    const other = document.createElement('canvas');
    other.style.cssText = 'width: 870px; height: 518px; position: absolute; left: 0; top: 0;';
    document.body.append(other);
    // A headless window's pixel ratio is 1: without one given the stage picks as in the app.
    const costView = new DanceView(other, options);
    const dancer = createDefaultCharacter(motion.skeleton);
    costView.setCharacter(dancer);
    costView.setMotion(motion);
    const gl = costView.stage.renderer.getContext();
    const pixel = new Uint8Array(4);
    const costs: number[] = [];
    for (let f = 0; f <= frames; f++) {
      const start = performance.now();
      costView.renderAt(1 + 0.1 * f, 0.1);
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      if (f > 0) costs.push(performance.now() - start); // the first compiles the programs
    }
    const quality = { ...costView.stage.quality };
    costView.dispose();
    dancer.dispose();
    other.remove();
    return { costs, quality };
  },
  /** Shows a dropped rig in the view instead of the default dancer. */
  async showGlbFixture(): Promise<void> {
    const loaded = await loadCharacterFromBytes(await fixtureGlb(), 'fixture.glb');
    view.setCharacter(loaded);
    character.dispose();
    character = loaded;
  },
};

declare global {
  interface Window {
    characterHarness?: typeof harness;
  }
}
window.characterHarness = harness;
harness.renderAt(0);
status.textContent = 'ready';
