// Which caches the service worker owns and which to drop: pure, so Node tests it.
// Names carry the build's version, so a new build fills new caches beside the old ones
// and the old ones go only once the new worker takes over (activate).

export const PRECACHE_PREFIX = 'danceanyway-precache-';
export const RUNTIME_PREFIX = 'danceanyway-runtime-';

/** What the build writes into sw.js: a content hash of the precached files, and their paths. */
export interface PrecacheManifest {
  readonly version: string;
  /** Paths relative to the worker's scope ('index.html', 'assets/x-abc.js', 'models/bps.onnx'). */
  readonly files: readonly string[];
  /** sha256 (hex) of each file's bytes as built: install stores only bytes that match. */
  readonly sha256: Readonly<Record<string, string>>;
}

export function precacheName(version: string): string {
  return `${PRECACHE_PREFIX}${version}`;
}

export function runtimeCacheName(version: string): string {
  return `${RUNTIME_PREFIX}${version}`;
}

/** Our caches of other versions; caches we do not own (e.g. the model store's) are kept. */
export function staleCaches(cacheNames: readonly string[], version: string): string[] {
  const keep = new Set([precacheName(version), runtimeCacheName(version)]);
  return cacheNames.filter((name) => (name.startsWith(PRECACHE_PREFIX) || name.startsWith(RUNTIME_PREFIX)) && !keep.has(name));
}

/**
 * The precached path a request maps to, or null. Pages are matched without their query
 * (index.html?seed=3&song=demo is index.html) and a folder means its index.html.
 */
export function precachedPath(requestUrl: string, scopeUrl: string, files: ReadonlySet<string>, isNavigation: boolean): string | null {
  const url = new URL(requestUrl);
  const scope = new URL(scopeUrl);
  if (url.origin !== scope.origin || !url.pathname.startsWith(scope.pathname)) return null;
  let path = decodeURIComponent(url.pathname.slice(scope.pathname.length));
  if (path === '' || path.endsWith('/')) path += 'index.html';
  if (url.search && !isNavigation) return null;
  return files.has(path) ? path : null;
}
