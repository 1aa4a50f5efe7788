// Turns a GLB of a Mixamo-named rig into a minimal VRM 1.0 file: the VRMC_vrm extension
// with meta and a humanoid map from VRM bone names to the rig's nodes.
import { MIXAMO_NAME, type HumanoidRole } from '../../web/character/humanoid.ts';

const GLB_MAGIC = 0x46546c67;
const JSON_CHUNK = 0x4e4f534a;

/** `version` 1: VRMC_vrm (VRM 1.0); 0: the older "VRM" extension (VRM 0.x, facing −Z in its spec). */
export function addVrmExtension(glb: ArrayBuffer, title = 'Fixture dancer', version: 0 | 1 = 1): ArrayBuffer {
  const view = new DataView(glb);
  if (view.getUint32(0, true) !== GLB_MAGIC) throw new Error('not a GLB');
  const jsonLength = view.getUint32(12, true);
  if (view.getUint32(16, true) !== JSON_CHUNK) throw new Error('GLB without a JSON chunk first');
  const json = JSON.parse(new TextDecoder().decode(new Uint8Array(glb, 20, jsonLength))) as {
    nodes?: { name?: string }[]; extensionsUsed?: string[]; extensions?: Record<string, unknown>;
  };
  const humanBones: Record<string, { node: number }> = {};
  (json.nodes ?? []).forEach((node, index) => {
    const bare = (node.name ?? '').replace(/^.*:/, '');
    for (const [role, name] of Object.entries(MIXAMO_NAME) as [HumanoidRole, string][]) {
      if (name === bare && role !== 'headTop') humanBones[role] = { node: index };
    }
  });
  const extension = version === 1
    ? {
      VRMC_vrm: {
        specVersion: '1.0',
        meta: { name: title, authors: ['DanceAnyWay tests'], licenseUrl: 'https://vrm.dev/licenses/1.0/' },
        humanoid: { humanBones },
      },
    }
    : {
      VRM: {
        specVersion: '0.0',
        meta: { title, author: 'DanceAnyWay tests', allowedUserName: 'Everyone', licenseName: 'CC0' },
        humanoid: { humanBones: Object.entries(humanBones).map(([bone, { node }]) => ({ bone, node, useDefaultValues: true })) },
      },
    };
  json.extensionsUsed = [...(json.extensionsUsed ?? []), ...Object.keys(extension)];
  json.extensions = { ...json.extensions, ...extension };
  const text = new TextEncoder().encode(JSON.stringify(json));
  const padded = Math.ceil(text.length / 4) * 4;
  const rest = new Uint8Array(glb, 20 + jsonLength); // the BIN chunk, header included
  const out = new Uint8Array(12 + 8 + padded + rest.length);
  const outView = new DataView(out.buffer);
  outView.setUint32(0, GLB_MAGIC, true);
  outView.setUint32(4, 2, true);
  outView.setUint32(8, out.length, true);
  outView.setUint32(12, padded, true);
  outView.setUint32(16, JSON_CHUNK, true);
  out.set(text, 20);
  out.fill(0x20, 20 + text.length, 20 + padded);
  out.set(rest, 20 + padded);
  return out.buffer;
}
