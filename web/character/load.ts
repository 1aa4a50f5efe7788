// Characters users bring: a dropped .glb, .gltf (self-contained) or .vrm file.
// Every failure becomes a CharacterLoadError with a message that says what to do.
import { Vector3, type Object3D } from 'three';
import { GLTFLoader, type GLTF } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { VRMLoaderPlugin, VRMUtils, type VRM, type VRMHumanBoneName } from '@pixiv/three-vrm';
import type { Character } from './character.ts';
import { disposeObjectTree } from './character.ts';
import { findMixamoRig, MissingBonesError, OPTIONAL_ROLES, REQUIRED_ROLES, type HumanoidRig, type HumanoidRole } from './humanoid.ts';

export const CHARACTER_FILE_TYPES: readonly string[] = Object.freeze(['.glb', '.gltf', '.vrm']);

export class CharacterLoadError extends Error {
  constructor(message: string, options?: { cause?: unknown }) {
    super(message, options);
    this.name = 'CharacterLoadError';
  }
}

const GLB_MAGIC = 0x46546c67; // "glTF", little-endian

function extensionOf(fileName: string): string {
  const dot = fileName.lastIndexOf('.');
  return dot < 0 ? '' : fileName.slice(dot).toLowerCase();
}

/** Loads a dropped file (File, or anything with a name and arrayBuffer()). */
export async function loadCharacterFile(file: { name: string; arrayBuffer(): Promise<ArrayBuffer> }): Promise<Character> {
  let bytes: ArrayBuffer;
  try {
    bytes = await file.arrayBuffer();
  } catch (error) {
    throw new CharacterLoadError(`Could not read "${file.name}" from disk: ${describe(error)}`, { cause: error });
  }
  return loadCharacterFromBytes(bytes, file.name);
}

/** Parses a character from the bytes of a .glb, .gltf or .vrm file named `fileName`. */
export async function loadCharacterFromBytes(bytes: ArrayBuffer, fileName: string): Promise<Character> {
  const extension = extensionOf(fileName);
  if (!CHARACTER_FILE_TYPES.includes(extension)) {
    throw new CharacterLoadError(`"${fileName}" is not a character file we can read. Drop a ${CHARACTER_FILE_TYPES.join(', ')} file (convert FBX to GLB first, e.g. with Blender).`);
  }
  if (bytes.byteLength < 12) throw new CharacterLoadError(`"${fileName}" is empty or truncated (${bytes.byteLength} bytes).`);
  const binary = new DataView(bytes).getUint32(0, true) === GLB_MAGIC;
  let data: ArrayBuffer | string = bytes;
  if (!binary) {
    if (extension !== '.gltf') throw new CharacterLoadError(`"${fileName}" is not a binary glTF (no "glTF" header): the file is damaged or not a ${extension} file.`);
    data = new TextDecoder().decode(bytes);
    checkSelfContained(data, fileName);
  }
  const loader = new GLTFLoader();
  loader.register((parser) => new VRMLoaderPlugin(parser));
  let gltf: GLTF;
  try {
    gltf = await loader.parseAsync(data, '');
  } catch (error) {
    throw new CharacterLoadError(`Could not read "${fileName}" as glTF: ${describe(error).replace(/\.$/, '')}. The file is damaged or not glTF 2.0: export it again from your 3D tool (as .glb or .vrm).`, { cause: error });
  }
  const vrm = (gltf.userData as { vrm?: VRM }).vrm;
  try {
    return vrm ? vrmCharacter(vrm, fileName) : gltfCharacter(gltf, fileName);
  } catch (error) {
    disposeObjectTree(gltf.scene);
    if (error instanceof MissingBonesError) throw error;
    throw new CharacterLoadError(`"${fileName}" loaded but is not usable as a dancer: ${describe(error)}`, { cause: error });
  }
}

/** A .gltf must carry its buffers and images inside (data: URIs): a dropped file has no folder. */
function checkSelfContained(text: string, fileName: string): void {
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (error) {
    throw new CharacterLoadError(`"${fileName}" is not valid glTF JSON (${describe(error)}). Export it again, or use .glb.`, { cause: error });
  }
  if (!json || typeof json !== 'object') throw new CharacterLoadError(`"${fileName}" is not a glTF document (expected a JSON object).`);
  const external: string[] = [];
  for (const key of ['buffers', 'images'] as const) {
    const list = (json as Record<string, unknown>)[key];
    if (!Array.isArray(list)) continue;
    for (const item of list) {
      const uri = item && typeof item === 'object' ? (item as { uri?: unknown }).uri : undefined;
      if (typeof uri === 'string' && !uri.startsWith('data:')) external.push(uri);
    }
  }
  if (external.length > 0) {
    throw new CharacterLoadError(`"${fileName}" refers to separate files (${external.slice(0, 3).join(', ')}${external.length > 3 ? ', …' : ''}) that a dropped .gltf cannot bring along. Export as .glb, or as .gltf with embedded data.`);
  }
}

function prepareMeshes(root: Object3D): void {
  root.traverse((node) => {
    const mesh = node as Object3D & { isMesh?: boolean; isSkinnedMesh?: boolean };
    if (mesh.isMesh) {
      mesh.castShadow = true;
      // Skinned bounds are the bind pose's; the dance leaves them behind.
      if (mesh.isSkinnedMesh) mesh.frustumCulled = false;
    }
  });
}

/** Leg lengths outside this range (metres) mean the file's units are not metres. */
const PLAUSIBLE_LEG_METRES = [0.3, 3] as const;
const TYPICAL_LEG_METRES = 0.85;

/**
 * A rig exported in centimetres without a scaling node would dance 100 times too large:
 * scale the whole character to a human leg length when its legs are implausible.
 */
function normalizeSize(root: Object3D, rig: HumanoidRig): void {
  root.updateMatrixWorld(true);
  const p = (o: Object3D) => o.getWorldPosition(new Vector3());
  const b = rig.bones;
  const leg = p(b.leftUpperLeg).distanceTo(p(b.leftLowerLeg)) + p(b.leftLowerLeg).distanceTo(p(b.leftFoot));
  if (!(leg > 0)) throw new Error('its left leg bones all sit at one point, so it cannot be sized or posed');
  if (leg < PLAUSIBLE_LEG_METRES[0] || leg > PLAUSIBLE_LEG_METRES[1]) {
    root.scale.multiplyScalar(TYPICAL_LEG_METRES / leg);
    root.updateMatrixWorld(true);
  }
}

function gltfCharacter(gltf: GLTF, fileName: string): Character {
  const rig = findMixamoRig(gltf.scene, `"${fileName}"`);
  normalizeSize(gltf.scene, rig);
  prepareMeshes(gltf.scene);
  return {
    name: fileName.replace(/\.[^.]+$/, ''), kind: 'gltf', object: gltf.scene, rig,
    afterPose: () => undefined,
    dispose: () => disposeObjectTree(gltf.scene),
  };
}

function vrmCharacter(vrm: VRM, fileName: string): Character {
  VRMUtils.rotateVRM0(vrm); // VRM 0.x faces −Z; turn it like VRM 1.0 (the retargeter copes either way)
  const bones: Partial<Record<HumanoidRole, Object3D>> = {};
  const missing: string[] = [];
  for (const role of [...REQUIRED_ROLES, ...OPTIONAL_ROLES]) {
    if (role === 'headTop') continue; // VRM has no head-top bone
    const node = vrm.humanoid.getNormalizedBoneNode(role as VRMHumanBoneName);
    if (node) bones[role] = node;
    else if ((REQUIRED_ROLES as readonly string[]).includes(role)) missing.push(role);
  }
  if (missing.length > 0) throw new MissingBonesError(missing, `The VRM "${fileName}"`);
  prepareMeshes(vrm.scene);
  vrm.scene.updateMatrixWorld(true);
  return {
    name: vrmTitle(vrm) || fileName.replace(/\.[^.]+$/, ''), kind: 'vrm', object: vrm.scene, rig: { bones: bones as HumanoidRig['bones'] },
    afterPose: (deltaSeconds) => vrm.update(deltaSeconds),
    dispose: () => VRMUtils.deepDispose(vrm.scene),
  };
}

/** VRM 1.0 meta has `name`, VRM 0.x has `title`. */
function vrmTitle(vrm: VRM): string {
  const meta = vrm.meta as unknown as { name?: unknown; title?: unknown } | undefined;
  const title = meta?.name ?? meta?.title;
  return typeof title === 'string' ? title : '';
}

function describe(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}
