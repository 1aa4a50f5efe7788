// The offline demo's service worker (built to dist/sw.js by precache-plugin.ts, which
// replaces __PRECACHE_MANIFEST__ with the build's file list and content hash).
//
// Install: every app file, onnxruntime's two .wasm builds, the models and the demo song go into a
// cache named after the build's version, each checked against its build-time sha256; the new worker then waits. Update: the page
// (register.ts) offers "Reload to update"; on that the waiting worker skips waiting, and
// activate deletes the caches of every other version. So a tab never runs half old,
// half new files, and an update needs one click, not closing every tab.
/// <reference lib="webworker" />
import { precacheName, precachedPath, runtimeCacheName, staleCaches, type PrecacheManifest } from './cache-plan.ts';

declare const self: ServiceWorkerGlobalScope;
declare const __PRECACHE_MANIFEST__: PrecacheManifest;

const manifest: PrecacheManifest = __PRECACHE_MANIFEST__;
const files = new Set(manifest.files);
const PRECACHE = precacheName(manifest.version);
const RUNTIME = runtimeCacheName(manifest.version);

self.addEventListener('install', (event) => {
  event.waitUntil(
    (async () => {
      const cache = await caches.open(PRECACHE);
      await Promise.all(manifest.files.map((file) => precacheVerified(cache, file)));
    })(),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    (async () => {
      const names = await caches.keys();
      await Promise.all(staleCaches(names, manifest.version).map((name) => caches.delete(name)));
      // The first visit's page becomes controlled without a reload (it works offline next).
      await self.clients.claim();
    })(),
  );
});

self.addEventListener('message', (event) => {
  const data: unknown = event.data;
  if (typeof data === 'object' && data !== null && (data as { type?: unknown }).type === 'skip-waiting') void self.skipWaiting();
  else if (typeof data === 'object' && data !== null && (data as { type?: unknown }).type === 'version') {
    event.ports[0]?.postMessage({ version: manifest.version, files: manifest.files.length });
  }
});

self.addEventListener('fetch', (event) => {
  const request = event.request;
  if (request.method !== 'GET') return;
  const path = precachedPath(request.url, self.registration.scope, files, request.mode === 'navigate');
  if (path !== null) {
    event.respondWith(fromPrecache(path, request));
    return;
  }
  if (new URL(request.url).origin !== self.location.origin) return;
  event.respondWith(networkThenCache(request));
});

/**
 * Stores one file only if its bytes are the ones this version was built with: a copy
 * damaged in transit fails the install (the old worker stays; the next visit retries)
 * instead of being served from the cache until the next version.
 * cache: 'reload' skips the HTTP cache, so a new version never stores an old file.
 */
async function precacheVerified(cache: Cache, file: string): Promise<void> {
  const url = new URL(file, self.registration.scope).href;
  const response = await fetch(new Request(url, { cache: 'reload' }));
  if (!response.ok) throw new Error(`offline cache: ${file}: HTTP ${response.status}`);
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', await response.clone().arrayBuffer()));
  const hex = Array.from(digest, (byte) => byte.toString(16).padStart(2, '0')).join('');
  if (hex !== manifest.sha256[file]) throw new Error(`offline cache: ${file} differs from this version's build (damaged in transit?)`);
  await cache.put(url, response);
}

/** Precached files are immutable for this version: the cache answers, the network only if it lost them. */
async function fromPrecache(path: string, request: Request): Promise<Response> {
  const cache = await caches.open(PRECACHE);
  const hit = await cache.match(new URL(path, self.registration.scope).href);
  return hit ?? fetch(request);
}

/** Anything else of ours (another song, a rig): the network first, a copy for offline use. */
async function networkThenCache(request: Request): Promise<Response> {
  const cache = await caches.open(RUNTIME);
  try {
    const response = await fetch(request);
    if (response.ok && response.type === 'basic' && !request.headers.has('range')) await cache.put(request, response.clone());
    return response;
  } catch (error) {
    const hit = await cache.match(request);
    if (hit) return hit;
    throw error;
  }
}
