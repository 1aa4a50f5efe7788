// Build-time half of the offline demo (Node, used by vite.config.ts): emits web/offline/sw.ts
// as dist/sw.js and writes into it the list of files to precache and a version, the hash
// of their contents, so any change to any precached file makes a new version.
import { createHash } from 'node:crypto';
import { readFile, readdir } from 'node:fs/promises';
import path from 'node:path';
import type { Plugin } from 'vite';
import type { PrecacheManifest } from './cache-plan.ts';

export const SERVICE_WORKER_FILE = 'sw.js';
const PLACEHOLDER = '__PRECACHE_MANIFEST__';

export interface PrecachePluginOptions {
  /** The service worker's source (absolute path). */
  readonly serviceWorkerEntry: string;
  /** The public folder (absolute path): its files are copied into dist/ as they are. */
  readonly publicDir: string;
}

/**
 * Which public files the demo needs offline: all but the parity fixture (a test input)
 * and the songs other than the demo (songs.json names it), which are cached when played.
 */
export function precachePublicFile(relativePath: string, demo: { audioFile: string; beatsFile: string } | null): boolean {
  if (relativePath === 'models/fixture.json') return false;
  if (relativePath.startsWith('songs/')) {
    const name = relativePath.slice('songs/'.length);
    return name === 'songs.json' || (demo !== null && (name === demo.audioFile || name === demo.beatsFile));
  }
  return true;
}

async function listFiles(root: string, relative = ''): Promise<string[]> {
  const entries = await readdir(path.join(root, relative), { withFileTypes: true });
  const out: string[] = [];
  for (const entry of entries) {
    const child = relative ? `${relative}/${entry.name}` : entry.name;
    if (entry.isDirectory()) out.push(...(await listFiles(root, child)));
    else if (entry.isFile()) out.push(child);
  }
  return out;
}

async function demoSong(publicDir: string): Promise<{ audioFile: string; beatsFile: string } | null> {
  try {
    const index = JSON.parse(await readFile(path.join(publicDir, 'songs/songs.json'), 'utf8')) as {
      demo?: unknown;
      songs?: { name?: unknown; audioFile?: unknown; beatsFile?: unknown }[];
    };
    const song = index.songs?.find((s) => s.name === index.demo);
    return song && typeof song.audioFile === 'string' && typeof song.beatsFile === 'string' ? { audioFile: song.audioFile, beatsFile: song.beatsFile } : null;
  } catch {
    return null;
  }
}

const sha256 = (data: string | Uint8Array): string => createHash('sha256').update(data).digest('hex');

export function precachePlugin(options: PrecachePluginOptions): Plugin {
  return {
    name: 'danceanyway-precache',
    apply: 'build',
    enforce: 'post',
    buildStart() {
      this.emitFile({ type: 'chunk', id: options.serviceWorkerEntry, fileName: SERVICE_WORKER_FILE });
    },
    async generateBundle(_output, bundle) {
      const worker = bundle[SERVICE_WORKER_FILE];
      if (!worker || worker.type !== 'chunk') this.error(`${SERVICE_WORKER_FILE} missing from the bundle`);
      if (worker.imports.length > 0) this.error(`${SERVICE_WORKER_FILE} must be one file, but imports ${worker.imports.join(', ')}`);
      const hashes = new Map<string, string>();
      for (const [fileName, item] of Object.entries(bundle)) {
        if (fileName === SERVICE_WORKER_FILE || fileName.endsWith('.map')) continue;
        hashes.set(fileName, sha256(item.type === 'chunk' ? item.code : item.source));
      }
      const demo = await demoSong(options.publicDir);
      for (const file of await listFiles(options.publicDir)) {
        if (precachePublicFile(file, demo)) hashes.set(file, sha256(await readFile(path.join(options.publicDir, file))));
      }
      const files = [...hashes.keys()].sort();
      const version = sha256(files.map((f) => `${f}:${hashes.get(f)}`).join('\n')).slice(0, 16);
      const manifest: PrecacheManifest = { version, files, sha256: Object.fromEntries(files.map((f) => [f, hashes.get(f) ?? ''])) };
      if (!worker.code.includes(PLACEHOLDER)) this.error(`${SERVICE_WORKER_FILE}: ${PLACEHOLDER} not found (was it renamed by the minifier?)`);
      worker.code = worker.code.replaceAll(PLACEHOLDER, JSON.stringify(manifest));
    },
  };
}
