// Build-time gzip of the large binary files (the runtime's .wasm, the networks' .onnx), and a
// preview server that sends those copies as they are (Node, used by vite.config.ts).
//
// `vite preview` gzips every response as it sends it, .wasm and .onnx included, on the same
// cores as the page it serves: on this 2-core machine a cold visit paid about a second of the
// server's CPU (zlib's default level: 0.66 s for the 14 MB runtime, 0.31 s for the 8.7 MB of
// networks) while the engine started (docs/JOURNEY.md "Compressed once, at build"). A static host does what this does with the
// files it finds beside them (nginx's gzip_static, for one): dist/ carries `<file>.gz` next
// to each, byte for byte the gzip of the file; a host without that sends the file itself.
import { createReadStream, existsSync, statSync } from 'node:fs';
import { readdir, readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { gzipSync } from 'node:zlib';
import type { Connect, Plugin } from 'vite';

/** Files worth compressing once: large, and sent on every cold visit. */
export const PRECOMPRESSED = /\.(wasm|onnx)$/;

const CONTENT_TYPES: Record<string, string> = { '.wasm': 'application/wasm', '.onnx': 'application/octet-stream' };

async function listFiles(root: string): Promise<string[]> {
  const out: string[] = [];
  for (const entry of await readdir(root, { withFileTypes: true })) {
    const full = path.join(root, entry.name);
    if (entry.isDirectory()) out.push(...(await listFiles(full)));
    else if (entry.isFile()) out.push(full);
  }
  return out;
}

/** Writes `<file>.gz` beside every PRECOMPRESSED file under `root`; returns the files written. */
export async function writeGzipCopies(root: string): Promise<string[]> {
  const written: string[] = [];
  for (const file of await listFiles(root)) {
    if (!PRECOMPRESSED.test(file)) continue;
    await writeFile(`${file}.gz`, gzipSync(await readFile(file)));
    written.push(`${file}.gz`);
  }
  return written;
}

/**
 * Middleware for a built app in `root`: a GET or HEAD of a PRECOMPRESSED file, from a client
 * that accepts gzip, is answered with its `.gz` copy (Content-Encoding gzip); anything else
 * goes on to the next handler.
 */
export function precompressedMiddleware(root: string): Connect.NextHandleFunction {
  return (req, res, next) => {
    if ((req.method !== 'GET' && req.method !== 'HEAD') || !req.url) return next();
    const pathname = decodeURIComponent(new URL(req.url, 'http://local').pathname);
    if (!PRECOMPRESSED.test(pathname) || !/\bgzip\b/.test(String(req.headers['accept-encoding'] ?? ''))) return next();
    const file = path.join(root, path.normalize(pathname));
    if (!file.startsWith(root + path.sep) || !existsSync(`${file}.gz`)) return next();
    res.statusCode = 200;
    res.setHeader('Content-Type', CONTENT_TYPES[path.extname(file)]);
    res.setHeader('Content-Encoding', 'gzip');
    res.setHeader('Content-Length', statSync(`${file}.gz`).size);
    res.setHeader('Vary', 'Accept-Encoding');
    res.setHeader('Cache-Control', 'no-cache');
    if (req.method === 'HEAD') return void res.end();
    createReadStream(`${file}.gz`).pipe(res);
  };
}

export function precompressedPlugin(): Plugin {
  let outDir = '';
  return {
    name: 'danceanyway-precompressed',
    configResolved(config) {
      outDir = path.resolve(config.root, config.build.outDir);
    },
    async closeBundle() {
      await writeGzipCopies(outDir);
    },
    configurePreviewServer(server) {
      // Before Vite's own compression and static files (the hook's body runs first).
      server.middlewares.use(precompressedMiddleware(outDir));
    },
  };
}
