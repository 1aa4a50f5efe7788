// A plain Node HTTP server for the widget and offline tests: built files only, no Vite.
// Routes map URL prefixes to folders; every response can carry a Content-Security-Policy,
// so the pages run under the policy the product promises.
import { createServer, type Server } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import path from 'node:path';

const CONTENT_TYPES: Readonly<Record<string, string>> = Object.freeze({
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.webmanifest': 'application/manifest+json',
  '.wasm': 'application/wasm',
  '.onnx': 'application/octet-stream',
  '.mp3': 'audio/mpeg',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.glb': 'model/gltf-binary',
});

/** The policy the widget and embed pages are designed for (no inline scripts, no eval). */
export const STRICT_CSP = "script-src 'self' 'wasm-unsafe-eval'; object-src 'none'; base-uri 'self'";

export interface StaticServer {
  readonly url: string;
  /** Every path requested, in order (query strings kept). */
  readonly requests: string[];
  close(): Promise<void>;
}

export interface StaticServerOptions {
  /** URL prefix ('/lib/') → folder; the longest matching prefix wins. */
  readonly routes: Readonly<Record<string, string>>;
  readonly csp?: string;
}

export async function startStaticServer(options: StaticServerOptions): Promise<StaticServer> {
  const prefixes = Object.keys(options.routes).sort((a, b) => b.length - a.length);
  const requests: string[] = [];
  const server: Server = createServer((req, res) => {
    const url = new URL(req.url ?? '/', 'http://localhost');
    requests.push(url.pathname + url.search);
    void (async () => {
      const prefix = prefixes.find((p) => url.pathname.startsWith(p));
      let file: string | null = null;
      if (prefix) {
        const root = options.routes[prefix];
        let relative = decodeURIComponent(url.pathname.slice(prefix.length));
        if (relative === '' || relative.endsWith('/')) relative += 'index.html';
        const candidate = path.resolve(root, relative);
        if (candidate.startsWith(path.resolve(root) + path.sep)) file = candidate;
      }
      const info = file ? await stat(file).catch(() => null) : null;
      if (!file || !info?.isFile()) {
        res.writeHead(404, { 'content-type': 'text/plain' });
        res.end('not found');
        return;
      }
      const headers: Record<string, string> = {
        'content-type': CONTENT_TYPES[path.extname(file).toLowerCase()] ?? 'application/octet-stream',
        'content-length': String(info.size),
        'cache-control': 'no-cache',
      };
      if (options.csp) headers['content-security-policy'] = options.csp;
      res.writeHead(200, headers);
      res.end(await readFile(file));
    })().catch((error: unknown) => {
      res.writeHead(500, { 'content-type': 'text/plain' });
      res.end(String(error));
    });
  });
  await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
  const address = server.address();
  if (!address || typeof address === 'string') throw new Error('static server has no TCP address');
  return {
    url: `http://127.0.0.1:${address.port}/`,
    requests,
    close: () => new Promise<void>((resolve) => server.close(() => resolve())),
  };
}
