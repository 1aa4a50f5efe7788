// Malformed character files (tests/helpers/bad-inputs.ts) through the loader under Node:
// each is refused with a CharacterLoadError or MissingBonesError whose message matches,
// within a time bound, and nothing is fetched for a .gltf that points elsewhere.
import { describe, expect, it } from 'vitest';
import { CharacterLoadError, loadCharacterFromBytes } from '../../../web/character/load.ts';
import { MissingBonesError } from '../../../web/character/humanoid.ts';
import { badCharacterInputs, within } from '../../helpers/bad-inputs.ts';

describe('malformed rigs (Node)', () => {
  it.each(badCharacterInputs().map((input) => [input.name, input] as const))('%s is refused with its message', async (_name, input) => {
    const fetched: string[] = [];
    const realFetch = globalThis.fetch;
    globalThis.fetch = ((url: string | URL | Request) => {
      fetched.push(String(url));
      return Promise.reject(new Error('no network in this test'));
    }) as typeof fetch;
    try {
      const error = await within(loadCharacterFromBytes(input.bytes.slice().buffer, input.name), 5_000, input.name).then(() => null, (e: unknown) => e);
      expect(error instanceof CharacterLoadError || error instanceof MissingBonesError, `${input.name} (${input.about}): ${String(error)}`).toBe(true);
      expect((error as Error).message).toMatch(input.message);
      expect(fetched).toEqual([]);
    } finally {
      globalThis.fetch = realFetch;
    }
  });
});
