// A model set in a local folder (Node: CLI, tests, bench). Browser code uses httpModelSource.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import type { ModelSource } from './model-store.ts';

export function folderModelSource(folder: string): ModelSource {
  const read = async (file: string): Promise<Buffer> => {
    const full = path.resolve(folder, file);
    try {
      return await readFile(full);
    } catch (error) {
      const code = (error as { code?: string }).code;
      throw new Error(
        code === 'ENOENT'
          ? `Model file ${full} does not exist. Export the model set into ${folder} (see models/README) or pass another folder.`
          : `Could not read model file ${full}: ${error instanceof Error ? error.message : String(error)}`,
      );
    }
  };
  return {
    location: folder,
    kind: 'file',
    readText: async (file) => (await read(file)).toString('utf8'),
    readBytes: async (file) => {
      const b = await read(file);
      return new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
    },
  };
}
