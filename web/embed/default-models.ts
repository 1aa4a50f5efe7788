// Where <dance-anyway> finds its networks when no models attribute names a folder.
import type { ModelFileUrls } from '../generation/model-store.ts';

/**
 * Neither a literal path nor import.meta.url itself inside new URL(): the npm package's
 * users' bundlers resolve (and webpack warns about) every `new URL(…, import.meta.url)`,
 * and this folder is not in the package.
 */
const LIBRARY_MODELS_PATH = '../models/';
const MODULE_URL = import.meta.url;
/**
 * The models used where no models attribute is set. The script-tag library and the app
 * find them in ../models/ beside this module; the npm package's entry points this at the
 * files it ships (useBundledModels), so a site's bundler emits them with the rest.
 */
let current: { readonly url: string; readonly files?: ModelFileUrls } = { url: new URL(LIBRARY_MODELS_PATH, MODULE_URL).href };

/**
 * Makes the default model set these per-file URLs (file name as spec.json names it →
 * URL). Call before the element is defined. The set is named by the folder seeds.json
 * ended up in (a bundler may inline the small spec.json as a data: URL, never seeds.json).
 */
export function useBundledModels(files: ModelFileUrls): void {
  const seeds = files['seeds.json'];
  if (seeds === undefined) throw new Error('useBundledModels: the model files must include seeds.json');
  current = { url: new URL('./', seeds).href, files };
}

/** The default model set: its folder URL and, for the npm package, each file's own URL. */
export function defaultModels(): { readonly url: string; readonly files?: ModelFileUrls } {
  return current;
}
