// Property-based fuzzing of the other byte/text parsers the project writes itself: the
// BVH reader, spec.json / seeds.json / fixture.json checking, and the .gltf pre-check of
// a dropped character. Each either returns a value or throws its own typed error (BVH:
// an Error whose message starts "BVH:"; specs: SpecError; characters: CharacterLoadError
// or MissingBonesError), within a time bound, whatever the input.
import fc from 'fast-check';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseBvh, writeBvh } from '../../../web/motion/bvh.ts';
import { parseGenerationSpec, SpecError } from '../../../web/generation/spec.ts';
import { parseSeedBank } from '../../../web/generation/seeds.ts';
import { parseFixture } from '../../../web/generation/fixture.ts';
import { CharacterLoadError, loadCharacterFromBytes } from '../../../web/character/load.ts';
import { MissingBonesError } from '../../../web/character/humanoid.ts';
import { randomPoses } from '../../helpers/dance-motion.ts';
import { repoRoot } from '../../helpers/browser.ts';

/** Runs `f`; a throw must satisfy `typed`, and the whole call must end within `ms`. */
function expectTypedOrValue(f: () => unknown, typed: (error: unknown) => boolean, ms = 1000): void {
  const started = performance.now();
  try {
    f();
  } catch (error) {
    if (!typed(error)) throw new Error(`untyped error: ${error instanceof Error ? `${error.name}: ${error.message}` : String(error)}`, { cause: error });
  }
  expect(performance.now() - started).toBeLessThan(ms);
}

const isBvhError = (e: unknown): boolean => e instanceof Error && e.message.startsWith('BVH:');
const isSpecError = (e: unknown): boolean => e instanceof SpecError;

describe('BVH reader (fuzzed)', () => {
  const valid = writeBvh(randomPoses(3, 5));
  const tokens = valid.split(/\s+/).filter(Boolean);
  const vocabulary = ['{', '}', 'JOINT', 'ROOT', 'End', 'Site', 'OFFSET', 'CHANNELS', 'MOTION', 'Frames:', 'Frame', 'Time:', '1e12', '-1', '4294967296', 'NaN', '0', '3', '6', 'Xrotation', 'Zposition'];
  const edit = fc.oneof(
    fc.record({ kind: fc.constant('replace' as const), at: fc.nat(), token: fc.oneof(fc.constantFrom(...vocabulary), fc.string({ maxLength: 6 })) }),
    fc.record({ kind: fc.constant('delete' as const), at: fc.nat(), token: fc.constant('') }),
    fc.record({ kind: fc.constant('insert' as const), at: fc.nat(), token: fc.constantFrom(...vocabulary) }),
  );

  it('a mutated file parses or throws "BVH: …", never anything else', () => {
    fc.assert(
      fc.property(fc.array(edit, { minLength: 1, maxLength: 6 }), (edits) => {
        const t = tokens.slice();
        for (const e of edits) {
          const at = e.at % (t.length + 1);
          if (e.kind === 'replace') t[Math.min(at, t.length - 1)] = e.token;
          else if (e.kind === 'delete') t.splice(at, 1);
          else t.splice(at, 0, e.token);
        }
        expectTypedOrValue(() => parseBvh(t.join(' ')), isBvhError);
      }),
      { numRuns: 1500 },
    );
  });

  it('random text and deep nesting get "BVH: …" errors', () => {
    fc.assert(fc.property(fc.string({ maxLength: 300 }), (text) => expectTypedOrValue(() => parseBvh(text), isBvhError)), { numRuns: 500 });
    const deep = `HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 0 ${'JOINT b { OFFSET 0 0 0 CHANNELS 0 '.repeat(2_000)}`;
    expectTypedOrValue(() => parseBvh(deep), isBvhError);
    const huge = 'HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 1 Xrotation } MOTION Frames: 1e12 Frame Time: 0.1 0';
    expectTypedOrValue(() => parseBvh(huge), isBvhError);
  });
});

describe('model set JSON checking (fuzzed)', () => {
  const folder = path.join(repoRoot, 'public/models');
  const specJson = JSON.parse(readFileSync(path.join(folder, 'spec.json'), 'utf8')) as Record<string, unknown>;
  const seedsJson = JSON.parse(readFileSync(path.join(folder, 'seeds.json'), 'utf8')) as Record<string, unknown>;
  const spec = parseGenerationSpec(specJson);

  /** Every path to a value inside `value` (objects and arrays, arrays sampled). */
  function paths(value: unknown, prefix: (string | number)[] = [], out: (string | number)[][] = []): (string | number)[][] {
    out.push(prefix);
    if (Array.isArray(value)) value.slice(0, 4).forEach((v, i) => paths(v, [...prefix, i], out));
    else if (value && typeof value === 'object') for (const [k, v] of Object.entries(value)) paths(v, [...prefix, k], out);
    return out;
  }

  function mutate(root: unknown, at: (string | number)[], replacement: unknown, remove: boolean): unknown {
    if (at.length === 0) return remove ? undefined : replacement;
    const copy = structuredClone(root) as Record<string | number, unknown>;
    let node = copy;
    for (const key of at.slice(0, -1)) node = node[key] as Record<string | number, unknown>;
    const last = at[at.length - 1];
    // Removing from an array shortens it (JSON has no holes).
    if (remove && Array.isArray(node) && typeof last === 'number') node.splice(last, 1);
    else if (remove) delete node[last];
    else node[last] = replacement;
    return copy;
  }

  const replacement = fc.oneof(fc.jsonValue({ maxDepth: 2 }), fc.constantFrom(-1, 0, 1e12, Number.MAX_SAFE_INTEGER, 0.5, '', 'B', null, [], {}));

  it.each([
    ['spec.json', specJson, (json: unknown) => parseGenerationSpec(json)],
    ['seeds.json', seedsJson, (json: unknown) => parseSeedBank(json, spec)],
  ] as const)('%s with any one field replaced or removed: parses or throws SpecError', (_name, json, parse) => {
    const all = paths(json);
    fc.assert(
      fc.property(fc.nat(all.length - 1), replacement, fc.boolean(), (index, value, remove) => {
        expectTypedOrValue(() => parse(mutate(json, all[index], value, remove)), isSpecError);
      }),
      { numRuns: 250 },
    );
  });

  it('fixture.json of any JSON shape: parses or throws SpecError', () => {
    fc.assert(fc.property(fc.jsonValue({ maxDepth: 4 }), (json) => expectTypedOrValue(() => parseFixture(json), isSpecError)), { numRuns: 500 });
  });
});

describe('dropped .gltf pre-check (fuzzed)', () => {
  const isCharacterError = (e: unknown): boolean => e instanceof CharacterLoadError || e instanceof MissingBonesError;

  it('any JSON (or text) as a .gltf is refused with a CharacterLoadError, never fetched', async () => {
    await fc.assert(
      fc.asyncProperty(fc.oneof(fc.jsonValue({ maxDepth: 3 }).map((v) => JSON.stringify(v) ?? ''), fc.string({ maxLength: 200 })), async (text) => {
        const bytes = new TextEncoder().encode(text.padEnd(12, ' '));
        const error = await loadCharacterFromBytes(bytes.buffer, 'fuzz.gltf').then(() => null, (e: unknown) => e);
        // The empty scene of an arbitrary JSON has no bones, so nothing loads as a dancer.
        expect(error).not.toBeNull();
        if (!isCharacterError(error)) throw new Error(`untyped error: ${String(error)}`, { cause: error });
      }),
      { numRuns: 300 },
    );
  });
});
