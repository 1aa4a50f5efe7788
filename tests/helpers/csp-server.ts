// The production build of the app (and of the widget library), served by a plain Node
// HTTP server that sets the Content-Security-Policy SECURITY.md promises on every
// response. Browser tests run the app under it and fail on any violation.
import { createServer, type Server } from 'node:http';
import { readFile, stat, mkdtemp, rm } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { build } from 'vite';
import type { BrowserContext, Page } from 'playwright-core';
import { repoRoot } from './browser.ts';

/**
 * The policy. Only the app's own origin, for everything; WebAssembly compilation is the
 * one relaxation ('wasm-unsafe-eval', onnxruntime's kernels); blob: for media and images
 * the page makes itself (the user's song, exported video and snapshots).
 */
export const APP_CSP = Object.freeze([
  "default-src 'self'",
  "script-src 'self' 'wasm-unsafe-eval'",
  "worker-src 'self'",
  "connect-src 'self'",
  "img-src 'self' blob: data:",
  "media-src 'self' blob:",
  "style-src 'self'",
  "font-src 'self'",
  "object-src 'none'",
  "base-uri 'none'",
  "form-action 'none'",
  "frame-ancestors 'self'",
]).join('; ');

const CONTENT_TYPES: Readonly<Record<string, string>> = Object.freeze({
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.svg': 'image/svg+xml',
  '.mp3': 'audio/mpeg',
  '.webmanifest': 'application/manifest+json',
});

export interface CspServer {
  /** http://127.0.0.1:PORT/ */
  readonly url: string;
  /** Paths answered 404 (requests the browser does not report to tests, such as favicons, too). */
  readonly notFound: string[];
  close(): Promise<void>;
}

/** Serves `root` (index.html for folders) with `csp` on every response, 404s included. */
export async function serveWithCsp(root: string, csp: string = APP_CSP): Promise<CspServer> {
  const base = path.resolve(root);
  const notFound: string[] = [];
  const server: Server = createServer((req, res) => {
    const security = { 'content-security-policy': csp, 'x-content-type-options': 'nosniff', 'cache-control': 'no-cache' };
    void (async () => {
      let relative = decodeURIComponent(new URL(req.url ?? '/', 'http://localhost').pathname);
      if (relative.endsWith('/')) relative += 'index.html';
      const file = path.resolve(base, `.${relative}`);
      const info = file.startsWith(base + path.sep) ? await stat(file).catch(() => null) : null;
      if (!info?.isFile()) {
        notFound.push(relative);
        res.writeHead(404, { ...security, 'content-type': 'text/plain' });
        res.end('not found');
        return;
      }
      const type = CONTENT_TYPES[path.extname(file).toLowerCase()] ?? 'application/octet-stream';
      res.writeHead(200, { ...security, 'content-type': type, 'content-length': String(info.size) });
      res.end(await readFile(file));
    })().catch((error: unknown) => {
      res.writeHead(500, { ...security, 'content-type': 'text/plain' });
      res.end(String(error));
    });
  });
  await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
  const address = server.address();
  if (!address || typeof address === 'string') throw new Error('CSP server has no TCP address');
  return { url: `http://127.0.0.1:${address.port}/`, notFound, close: () => new Promise<void>((resolve) => server.close(() => resolve())) };
}

/** Builds the app (vite.config.ts) into a fresh temporary folder, so dist/ of others is untouched. */
export async function buildApp(): Promise<{ outDir: string; remove(): Promise<void> }> {
  const outDir = await mkdtemp(path.join(tmpdir(), 'app-build-'));
  await build({ configFile: path.join(repoRoot, 'vite.config.ts'), build: { outDir, emptyOutDir: true }, logLevel: 'error' });
  return { outDir, remove: () => rm(outDir, { recursive: true, force: true }) };
}

/** What a page did that the security promises forbid. */
export interface PolicyWatch {
  /** CSP violations: securitypolicyviolation events of the page and console reports (workers too). */
  readonly violations: string[];
  /** Every URL requested by the page and its workers. */
  readonly requests: string[];
  /** Requests to anything but `origin` (blob: and data: URLs are the page's own). */
  thirdParty(origin: string): string[];
}

/**
 * Watches a context before its page opens: every request (context-wide, so workers'
 * fetches count) and every CSP violation (an init script listens for the event; the
 * browser's console report covers workers, where no page script runs).
 */
export async function watchPolicy(context: BrowserContext): Promise<PolicyWatch> {
  const violations: string[] = [];
  const requests: string[] = [];
  context.on('request', (request) => requests.push(request.url()));
  await context.exposeBinding('__reportCspViolation', (_source, text: string) => {
    violations.push(text);
  });
  await context.addInitScript(() => {
    const report = (window as unknown as { __reportCspViolation(text: string): void }).__reportCspViolation;
    document.addEventListener('securitypolicyviolation', (event) => {
      report(`${event.violatedDirective} blocked ${event.blockedURI || '(inline)'} at ${event.sourceFile}:${event.lineNumber}`);
    });
  });
  const onPage = (page: Page): void => {
    page.on('console', (message) => {
      if (/Content Security Policy/i.test(message.text())) violations.push(`console: ${message.text()}`);
    });
    page.on('worker', (worker) => {
      worker.on('console', (message) => {
        if (/Content Security Policy/i.test(message.text())) violations.push(`worker console: ${message.text()}`);
      });
    });
  };
  context.pages().forEach(onPage);
  context.on('page', onPage);
  return {
    violations,
    requests,
    thirdParty: (origin) => requests.filter((url) => !url.startsWith(origin) && !url.startsWith('blob:') && !url.startsWith('data:')),
  };
}
