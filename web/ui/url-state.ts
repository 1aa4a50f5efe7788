// What the address bar carries: the dance's seed, its beat edits (`edits=`, the form of
// web/generation/edits.ts `editsToUrl`), and `song=demo` when the bundled demo song plays. A user's own song is never put in the URL (it never leaves the device).

/** Largest seed we hand out and accept: a non-negative 31-bit integer. */
export const MAX_SEED = 0x7fffffff;

export interface ShareState {
  /** The generation seed, or null when the URL carries none (or an unusable one). */
  readonly seed: number | null;
  /** True when the URL asks for the bundled demo song. */
  readonly demoSong: boolean;
  /** The beat edits' URL form, or null for none (checked against the song when it is known). */
  readonly edits?: string | null;
}

/** Reads `?seed=N&song=demo`; anything malformed is ignored rather than trusted. */
export function readShareState(search: string): ShareState {
  const params = new URLSearchParams(search);
  const rawSeed = params.get('seed');
  let seed: number | null = null;
  if (rawSeed !== null && /^\d{1,10}$/.test(rawSeed)) {
    const value = Number(rawSeed);
    if (value <= MAX_SEED) seed = value;
  }
  const edits = params.get('edits');
  return { seed, demoSong: params.get('song') === 'demo', edits: edits && /^[A-Za-z0-9_.-]{1,20000}$/.test(edits) ? edits : null };
}

/**
 * The query string for a state, keeping unrelated parameters of `currentSearch`
 * in place (so a link with other flags survives a new dance).
 */
export function writeShareState(currentSearch: string, state: ShareState): string {
  const params = new URLSearchParams(currentSearch);
  if (state.seed === null) params.delete('seed');
  else params.set('seed', String(state.seed));
  if (state.edits) params.set('edits', state.edits);
  else params.delete('edits');
  if (state.demoSong) params.set('song', 'demo');
  else params.delete('song');
  const query = params.toString();
  return query ? `?${query}` : '';
}

/** A fresh random seed from the platform's CSPRNG (uniform over 0..MAX_SEED). */
export function randomSeed(): number {
  const word = new Uint32Array(1);
  crypto.getRandomValues(word);
  return word[0] & MAX_SEED;
}
