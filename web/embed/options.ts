// The widget's options, read from its attributes (or the iframe page's query string):
// one parser for both, so <dance-anyway> and embed.html accept exactly the same values.
// Pure (no DOM): unit-tested under Node.
import { editsFromUrl } from '../generation/edits.ts';

export const WIDGET_ATTRIBUTES = Object.freeze(['src', 'character', 'seed', 'edits', 'autoplay', 'controls', 'listen', 'models'] as const);
export type WidgetAttribute = (typeof WIDGET_ATTRIBUTES)[number];

/** Largest seed accepted: a non-negative 31-bit integer, as the app's share links. */
export const MAX_WIDGET_SEED = 0x7fffffff;

export const CHARACTER_KEYWORDS = Object.freeze(['default', 'stick'] as const);
const CHARACTER_EXTENSIONS = Object.freeze(['.glb', '.gltf', '.vrm']);

export type CharacterOption =
  | { readonly kind: 'default' }
  | { readonly kind: 'stick' }
  /** A .glb / .gltf / .vrm file, absolute URL; `fileName` is the last path segment. */
  | { readonly kind: 'url'; readonly url: string; readonly fileName: string };

export interface WidgetOptions {
  /** Absolute URL of the song, or null when none is set. */
  readonly src: string | null;
  readonly character: CharacterOption;
  readonly seed: number;
  /** Beat edits in the app link's `edits=` form (web/generation/edits.ts), or null. */
  readonly edits: string | null;
  readonly autoplay: boolean;
  readonly controls: boolean;
  /** A Listen button: the dancer dances to the music the microphone hears (live mode). */
  readonly listen: boolean;
  /** Absolute URL of the folder holding spec.json, seeds.json and the networks (ends in /). */
  readonly modelsUrl: string;
}

/** An attribute value the widget cannot use: the message says what to write instead. */
export class WidgetOptionError extends Error {
  constructor(readonly attribute: WidgetAttribute, message: string) {
    super(message);
    this.name = 'WidgetOptionError';
  }
}

/** Boolean attributes follow HTML: present means on; the query-string forms "0"/"false" mean off. */
export function readFlag(value: string | null): boolean {
  if (value === null) return false;
  const v = value.trim().toLowerCase();
  return v !== '0' && v !== 'false' && v !== 'no' && v !== 'off';
}

function absoluteUrl(value: string, baseUrl: string, attribute: WidgetAttribute): URL {
  try {
    return new URL(value.trim(), baseUrl);
  } catch {
    throw new WidgetOptionError(attribute, `The ${attribute} attribute "${value}" is not a URL. Give a path such as "song.mp3" or a full https:// address.`);
  }
}

function httpOnly(url: URL, attribute: WidgetAttribute, value: string): URL {
  if (url.protocol !== 'http:' && url.protocol !== 'https:' && url.protocol !== 'blob:') {
    throw new WidgetOptionError(attribute, `The ${attribute} attribute "${value}" uses ${url.protocol}; only http:, https: (and blob:) addresses can be loaded.`);
  }
  return url;
}

export function parseSeed(value: string | null): number {
  if (value === null || value.trim() === '') return 0;
  const text = value.trim();
  if (!/^\d{1,10}$/.test(text) || Number(text) > MAX_WIDGET_SEED) {
    throw new WidgetOptionError('seed', `The seed attribute must be a whole number from 0 to ${MAX_WIDGET_SEED}, got "${value}".`);
  }
  return Number(text);
}

export function parseCharacter(value: string | null, baseUrl: string): CharacterOption {
  const text = value?.trim() ?? '';
  if (text === '' || text === 'default') return { kind: 'default' };
  if (text === 'stick') return { kind: 'stick' };
  const url = httpOnly(absoluteUrl(text, baseUrl, 'character'), 'character', text);
  const fileName = decodeURIComponent(url.pathname.split('/').pop() ?? '');
  const lower = fileName.toLowerCase();
  if (!CHARACTER_EXTENSIONS.some((e) => lower.endsWith(e))) {
    throw new WidgetOptionError(
      'character',
      `The character attribute must be ${CHARACTER_KEYWORDS.join(' or ')}, or the URL of a ${CHARACTER_EXTENSIONS.join(', ')} file; got "${text}".`,
    );
  }
  return { kind: 'url', url: url.href, fileName };
}

/** The app link's `edits=` value, checked for form here and against the song when it is known. */
function parseEdits(value: string | null): string | null {
  if (value === null || value.trim() === '') return null;
  if (editsFromUrl(value.trim()) === null) {
    throw new WidgetOptionError('edits', `The edits attribute must be the edits= value of an app link (like "120d4567.130m"), got "${value}".`);
  }
  return value.trim();
}

/**
 * Reads every option through `get` (an attribute or query-parameter lookup); relative
 * URLs resolve against `baseUrl` (the page), the default models folder is `defaultModelsUrl`.
 */
export function parseWidgetOptions(get: (name: WidgetAttribute) => string | null, baseUrl: string, defaultModelsUrl: string): WidgetOptions {
  const src = get('src');
  const models = get('models');
  const modelsUrl = models === null || models.trim() === '' ? new URL(defaultModelsUrl, baseUrl) : httpOnly(absoluteUrl(models, baseUrl, 'models'), 'models', models);
  if (!modelsUrl.pathname.endsWith('/')) modelsUrl.pathname += '/';
  return {
    src: src === null || src.trim() === '' ? null : httpOnly(absoluteUrl(src, baseUrl, 'src'), 'src', src).href,
    character: parseCharacter(get('character'), baseUrl),
    seed: parseSeed(get('seed')),
    edits: parseEdits(get('edits')),
    autoplay: readFlag(get('autoplay')),
    controls: readFlag(get('controls')),
    listen: readFlag(get('listen')),
    modelsUrl: modelsUrl.href,
  };
}
