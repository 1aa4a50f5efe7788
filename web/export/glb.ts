// GLB of the character with the dance as its animation: the rig is posed at every
// sample time, each node's local transform is recorded, and three's GLTFExporter writes
// the character (meshes, skin, bones) with one animation clip. Nodes that never move
// get no track, so a 3-minute dance stays a few MB.
import {
  AnimationClip, Object3D, QuaternionKeyframeTrack, VectorKeyframeTrack, type KeyframeTrack,
} from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { nextMacrotask } from '../util/macrotask.ts';

export interface GlbExportOptions {
  /** The character to export, meshes, skin and bones (not the floor or lights). */
  readonly root: Object3D;
  readonly durationSeconds: number;
  /** Keys per second; 30 keeps the 10 fps motion's in-between poses as the app shows them. */
  readonly sampleFps: number;
  /** Puts the rig into the pose for this song time (and updates its matrices). */
  poseAt(timeSeconds: number): void;
  readonly clipName: string;
  readonly signal?: AbortSignal;
  onProgress?(fraction: number): void;
}

/** How many poses are sampled between yields to the page, so sampling is no long task. */
const SAMPLES_PER_SLICE = 60;
const EPSILON = 1e-6;

function throwIfAborted(signal: AbortSignal | undefined): void {
  if (signal?.aborted) throw new DOMException('The export was cancelled.', 'AbortError');
}

/** Track target names: the node's name when unique, else its uuid (both bind in three). */
function trackTargets(nodes: readonly Object3D[]): string[] {
  const counts = new Map<string, number>();
  for (const node of nodes) counts.set(node.name, (counts.get(node.name) ?? 0) + 1);
  return nodes.map((node) => (node.name && counts.get(node.name) === 1 && !/[[\].:/]/.test(node.name) ? node.name : node.uuid));
}

function varies(values: Float32Array, width: number): boolean {
  for (let i = width; i < values.length; i++) {
    if (Math.abs(values[i] - values[i % width]) > EPSILON) return true;
  }
  return false;
}

/** Samples the dance on the rig into an AnimationClip over the subtree of `root`. */
export async function sampleDanceClip(options: GlbExportOptions): Promise<AnimationClip> {
  const { root, durationSeconds, sampleFps } = options;
  if (!(durationSeconds > 0) || !(sampleFps > 0)) {
    throw new RangeError(`A dance export needs a positive duration and rate (got ${durationSeconds} s at ${sampleFps} fps).`);
  }
  const nodes: Object3D[] = [];
  root.traverse((node) => nodes.push(node));
  // The file's static node transforms must be the rig's rest pose (a tool that loads it,
  // or a retargeter, reads them as such): remember it and put it back after sampling.
  const rest = nodes.map((node) => ({ p: node.position.clone(), q: node.quaternion.clone(), s: node.scale.clone() }));
  const restoreRest = (): void => {
    nodes.forEach((node, n) => {
      node.position.copy(rest[n].p);
      node.quaternion.copy(rest[n].q);
      node.scale.copy(rest[n].s);
    });
    root.updateMatrixWorld(true);
  };
  try {
    return await sampleNodes(options, nodes);
  } finally {
    restoreRest();
  }
}

async function sampleNodes(options: GlbExportOptions, nodes: readonly Object3D[]): Promise<AnimationClip> {
  const { durationSeconds, sampleFps } = options;
  const sampleCount = Math.floor(durationSeconds * sampleFps) + 1;
  const times = new Float32Array(sampleCount);
  // (nodes × samples × 3) positions and (nodes × samples × 4) quaternions, local space.
  const positions = nodes.map(() => new Float32Array(sampleCount * 3));
  const quaternions = nodes.map(() => new Float32Array(sampleCount * 4));
  const scales = nodes.map(() => new Float32Array(sampleCount * 3));
  for (let s = 0; s < sampleCount; s++) {
    if (s % SAMPLES_PER_SLICE === 0) {
      throwIfAborted(options.signal);
      options.onProgress?.(s / sampleCount);
      await nextMacrotask();
    }
    const timeSeconds = Math.min(durationSeconds, s / sampleFps);
    times[s] = timeSeconds;
    options.poseAt(timeSeconds);
    for (let n = 0; n < nodes.length; n++) {
      nodes[n].position.toArray(positions[n], s * 3);
      nodes[n].quaternion.toArray(quaternions[n], s * 4);
      nodes[n].scale.toArray(scales[n], s * 3);
    }
  }
  const targets = trackTargets(nodes);
  const tracks: KeyframeTrack[] = [];
  nodes.forEach((_, n) => {
    if (varies(positions[n], 3)) tracks.push(new VectorKeyframeTrack(`${targets[n]}.position`, times, positions[n]));
    if (varies(quaternions[n], 4)) tracks.push(new QuaternionKeyframeTrack(`${targets[n]}.quaternion`, times, quaternions[n]));
    if (varies(scales[n], 3)) tracks.push(new VectorKeyframeTrack(`${targets[n]}.scale`, times, scales[n]));
  });
  if (tracks.length === 0) throw new Error('The character did not move during the dance, so there is nothing to animate.');
  options.onProgress?.(1);
  return new AnimationClip(options.clipName, durationSeconds, tracks);
}

/** The character with the dance as its only animation, as GLB bytes. */
export async function exportDanceGlb(options: GlbExportOptions): Promise<ArrayBuffer> {
  const clip = await sampleDanceClip(options);
  throwIfAborted(options.signal);
  const exporter = new GLTFExporter();
  const result = await exporter.parseAsync(options.root, { binary: true, animations: [clip], onlyVisible: false });
  if (!(result instanceof ArrayBuffer)) throw new Error('The GLB exporter returned JSON instead of binary data.');
  return result;
}
