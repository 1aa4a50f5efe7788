// Where the shipped model set comes from: over HTTP (browser, worker) with a Cache
// Storage copy keyed by each file's sha256, or from a folder (Node: see node-source.ts).
// Every byte that reaches onnxruntime is checked against spec.json first.
import { MODEL_NAMES, parseGenerationSpec, verifyModelBytes, type GenerationSpec, type ModelName } from './spec.ts';
import { parseSeedBank, type SeedBank } from './seeds.ts';

/** Reads the files of a model set by their names in spec.json ("spec.json", "bps.onnx", ...). */
export interface ModelSource {
  /** Shown in error messages: the folder or base URL. */
  readonly location: string;
  /** How bytes arrive: over the network (worth caching) or from local files. */
  readonly kind: 'network' | 'file';
  readText(file: string): Promise<string>;
  readBytes(file: string): Promise<Uint8Array>;
}

/** Where each model's bytes came from on this load. */
export type ModelOrigin = 'cache' | 'network' | 'file';

export interface LoadedModelSet {
  readonly spec: GenerationSpec;
  readonly seeds: SeedBank;
  readonly bytes: Readonly<Record<ModelName, Uint8Array>>;
  readonly origins: Readonly<Record<ModelName, ModelOrigin>>;
}

/**
 * A model set on its way in: spec and seeds read, each network's verified bytes as they
 * arrive (the three load side by side), so that a session can be created from the first
 * network while the others are still on their way.
 */
export interface ModelSetLoad {
  readonly spec: GenerationSpec;
  readonly seeds: SeedBank;
  readonly bytes: Readonly<Record<ModelName, Promise<Uint8Array>>>;
  /** The whole set, once every network is verified; rejects with the first network's error. */
  readonly set: Promise<LoadedModelSet>;
  /** Settles once the networks fetched now are in Cache Storage (or could not be stored). */
  readonly stored: Promise<void>;
}

export interface LoadOptions {
  /** Cache Storage bucket; null turns the cache off. Ignored where `caches` is missing. */
  readonly cacheName?: string | null;
}

export const DEFAULT_CACHE_NAME = 'danceanyway-models-v1';

function parseJson(text: string, file: string): unknown {
  try {
    return JSON.parse(text);
  } catch (error) {
    throw new Error(`${file}: not valid JSON (${error instanceof Error ? error.message : String(error)}). Re-export the model set.`);
  }
}

/**
 * Where each file of a model set lives when they are not in one folder: file name (as
 * spec.json names it) → absolute URL. The npm package's entry makes one with a
 * `new URL('./models/…', import.meta.url)` per file, so the site's bundler emits each.
 */
export type ModelFileUrls = Readonly<Record<string, string>>;

/**
 * A data: URL's bytes, read in place: a bundler may inline a small file (spec.json) as
 * one, and a strict `connect-src 'self'` would refuse to fetch it.
 */
export function readDataUrl(url: string): Uint8Array {
  const comma = url.indexOf(',');
  if (!url.startsWith('data:') || comma < 0) throw new Error(`Not a data: URL: ${url.slice(0, 40)}…`);
  const header = url.slice(5, comma);
  const payload = url.slice(comma + 1);
  if (header.split(';').includes('base64')) return Uint8Array.from(atob(payload), (c) => c.charCodeAt(0));
  return new TextEncoder().encode(decodeURIComponent(payload));
}

/**
 * Fetches files relative to a base URL, or from `fileUrls` where given; HTTP errors name
 * the URL and status.
 */
export function httpModelSource(baseUrl: string, fileUrls?: ModelFileUrls): ModelSource {
  const base = new URL(baseUrl.endsWith('/') ? baseUrl : `${baseUrl}/`, globalThis.location?.href);
  const locate = (file: string): string => {
    if (!fileUrls) return new URL(file, base).href;
    const url = fileUrls[file];
    if (url === undefined) {
      throw new Error(`The bundled model set has no file "${file}" (it has ${Object.keys(fileUrls).join(', ')}). Set the models attribute to a folder that holds it.`);
    }
    return url;
  };
  const get = async (file: string): Promise<Response> => {
    const url = locate(file);
    if (url.startsWith('data:')) return new Response(readDataUrl(url).slice().buffer);
    let response: Response;
    try {
      response = await fetch(url);
    } catch (error) {
      throw new Error(`Could not fetch ${url}: ${error instanceof Error ? error.message : String(error)}`);
    }
    if (!response.ok) throw new Error(`Could not fetch ${url}: HTTP ${response.status}`);
    return response;
  };
  return {
    location: base.href,
    kind: 'network',
    readText: async (file) => (await get(file)).text(),
    readBytes: async (file) => new Uint8Array(await (await get(file)).arrayBuffer()),
  };
}

/** The cache key of a model: its content hash, so a new model never reads an old copy. */
function cacheKey(sha256: string): string {
  return new URL(`/__danceanyway-model-cache/${sha256}.onnx`, globalThis.location?.href ?? 'http://localhost/').href;
}

async function openCache(name: string | null): Promise<Cache | null> {
  if (name === null || typeof caches === 'undefined') return null;
  try {
    return await caches.open(name);
  } catch {
    // Opaque origins and some private modes refuse Cache Storage: load without it.
    return null;
  }
}

/**
 * One network's verified bytes, from the cache when a good copy is there. A fetched copy is
 * written to the cache beside the rest of the start-up (`stored`), not before the bytes are
 * handed on; a cache that refuses it (quota, private mode) only means the next visit fetches.
 */
async function loadModel(
  source: ModelSource,
  spec: GenerationSpec,
  name: ModelName,
  cache: Cache | null,
): Promise<{ data: Uint8Array; origin: ModelOrigin; stored: Promise<void> }> {
  const entry = spec.models[name];
  const key = cacheKey(entry.sha256);
  const cached = cache ? await cache.match(key) : undefined;
  if (cached) {
    const data = new Uint8Array(await cached.arrayBuffer());
    try {
      await verifyModelBytes(name, entry, data);
      return { data, origin: 'cache', stored: Promise.resolve() };
    } catch {
      // A damaged cached copy is dropped and fetched again.
      await cache?.delete(key);
    }
  }
  const data = await source.readBytes(entry.file);
  await verifyModelBytes(name, entry, data);
  const stored = cache
    ? cache.put(key, new Response(data.slice().buffer, { headers: { 'content-type': 'application/octet-stream' } })).catch(() => undefined)
    : Promise.resolve();
  return { data, origin: source.kind, stored };
}

/** Reads spec.json and seeds.json and starts loading the three networks (startModelSet's result). */
export async function startModelSet(source: ModelSource, options: LoadOptions = {}): Promise<ModelSetLoad> {
  const [specText, seedsText] = await Promise.all([source.readText('spec.json'), source.readText('seeds.json')]);
  const spec = parseGenerationSpec(parseJson(specText, 'spec.json'), 'spec.json');
  const seeds = parseSeedBank(parseJson(seedsText, 'seeds.json'), spec, 'seeds.json');
  const cacheName = options.cacheName === undefined ? DEFAULT_CACHE_NAME : options.cacheName;
  const cache = source.kind === 'network' ? await openCache(cacheName) : null;
  // The three networks load side by side: their fetches overlap the hashing of the others.
  const loading = MODEL_NAMES.map((name) => loadModel(source, spec, name, cache));
  const bytes = {} as Record<ModelName, Promise<Uint8Array>>;
  MODEL_NAMES.forEach((name, i) => {
    bytes[name] = loading[i].then((m) => m.data);
    // Whoever waits for one network sees its error; `set` carries the first one for the rest.
    bytes[name].catch(() => undefined);
  });
  const set = Promise.all(loading).then((loaded): LoadedModelSet => {
    const done = {} as Record<ModelName, Uint8Array>;
    const origins = {} as Record<ModelName, ModelOrigin>;
    MODEL_NAMES.forEach((name, i) => {
      done[name] = loaded[i].data;
      origins[name] = loaded[i].origin;
    });
    return { spec, seeds, bytes: done, origins };
  });
  set.catch(() => undefined);
  const stored = Promise.allSettled(loading).then(async (results) => {
    await Promise.all(results.map((r) => (r.status === 'fulfilled' ? r.value.stored : undefined)));
  });
  return { spec, seeds, bytes, set, stored };
}

/** Loads spec.json, seeds.json and the three networks, verifying each network's bytes (and storing them in the cache). */
export async function loadModelSet(source: ModelSource, options: LoadOptions = {}): Promise<LoadedModelSet> {
  const load = await startModelSet(source, options);
  const set = await load.set;
  await load.stored;
  return set;
}
