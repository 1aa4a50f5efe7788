// web/build/precompressed-plugin.ts: the .gz copies written at build are the files' gzip, and
// the preview middleware sends them to a client that accepts gzip (a real HTTP server and
// Node's fetch, which decodes them), the file itself reaching anyone else.
import { mkdtempSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { createServer, type Server } from 'node:http';
import type { AddressInfo } from 'node:net';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { gunzipSync } from 'node:zlib';
import { afterAll, beforeAll, expect, test } from 'vitest';
import { precompressedMiddleware, writeGzipCopies } from '../../../web/build/precompressed-plugin.ts';

const root = mkdtempSync(path.join(tmpdir(), 'dance-precompressed-'));
const model = Uint8Array.from({ length: 50_000 }, (_, i) => (i * 7919) % 251);
let server: Server;
let base = '';

beforeAll(async () => {
  mkdirSync(path.join(root, 'models'));
  writeFileSync(path.join(root, 'models', 'rps.onnx'), model);
  writeFileSync(path.join(root, 'models', 'spec.json'), '{"fps":10}');
  const handle = precompressedMiddleware(root);
  server = createServer((req, res) => handle(req, res, () => {
    // The next handler: the static files themselves, uncompressed.
    try {
      res.end(readFileSync(path.join(root, new URL(req.url ?? '/', 'http://x').pathname)));
    } catch {
      res.statusCode = 404;
      res.end();
    }
  }));
  await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
  base = `http://127.0.0.1:${(server.address() as AddressInfo).port}`;
});
afterAll(() => new Promise<void>((resolve) => server.close(() => resolve())));

test('the build writes a gzip copy beside each .wasm and .onnx, and of nothing else', async () => {
  const written = await writeGzipCopies(root);
  expect(written.map((f) => path.relative(root, f))).toEqual(['models/rps.onnx.gz']);
  expect(new Uint8Array(gunzipSync(readFileSync(path.join(root, 'models', 'rps.onnx.gz'))))).toEqual(model);
});

test('a client that accepts gzip gets the copy, encoded; the bytes it reads are the file\'s', async () => {
  const gz = readFileSync(path.join(root, 'models', 'rps.onnx.gz'));
  const res = await fetch(`${base}/models/rps.onnx`, { headers: { 'accept-encoding': 'gzip' } });
  expect(res.headers.get('content-encoding')).toBe('gzip');
  expect(Number(res.headers.get('content-length'))).toBe(gz.length);
  expect(res.headers.get('content-type')).toBe('application/octet-stream');
  expect(new Uint8Array(await res.arrayBuffer())).toEqual(model);
});

test('without gzip, for other files and for a file without a copy the next handler answers', async () => {
  const plain = await fetch(`${base}/models/rps.onnx`, { headers: { 'accept-encoding': 'identity' } });
  expect(plain.headers.get('content-encoding')).toBeNull();
  expect(new Uint8Array(await plain.arrayBuffer())).toEqual(model);
  const json = await fetch(`${base}/models/spec.json`, { headers: { 'accept-encoding': 'gzip' } });
  expect(json.headers.get('content-encoding')).toBeNull();
  expect(await json.text()).toBe('{"fps":10}');
  const missing = await fetch(`${base}/models/traj.onnx`, { headers: { 'accept-encoding': 'gzip' } });
  expect(missing.status).toBe(404);
});
