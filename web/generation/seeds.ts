// seeds.json: real 2 s pose sequences from the training set that start window 0.
import { FieldReader, SpecError, describe, type GenerationSpec } from './spec.ts';

export interface SeedEntry {
  readonly name: string;
  /** (seedFrames × bones × 3) unit bone vectors. */
  readonly poses: Float32Array;
  /** Height of the root joint above the floor at the seed's first frame, metres. */
  readonly rootHeightMetres: number;
}

export interface SeedBank {
  readonly seeds: readonly SeedEntry[];
}

/** Flattens a nested number array of exactly `shape`, naming the first offending index. */
export function flattenNumbers(value: unknown, shape: readonly number[], file: string, field: string): Float32Array {
  const size = shape.reduce((a, b) => a * b, 1);
  const out = new Float32Array(size);
  let written = 0;
  const walk = (v: unknown, depth: number, at: string): void => {
    if (depth === shape.length) {
      if (typeof v !== 'number' || !Number.isFinite(v)) throw new SpecError(file, at, 'a finite number', describe(v));
      out[written++] = v;
      return;
    }
    if (!Array.isArray(v) || v.length !== shape[depth]) {
      throw new SpecError(file, at, `an array of length ${shape[depth]} (shape [${shape.join(', ')}])`, describe(v));
    }
    v.forEach((x, i) => walk(x, depth + 1, `${at}[${i}]`));
  };
  // A flat list of `size` numbers is accepted as well as the nested form.
  if (Array.isArray(value) && value.length === size && shape.length > 1 && typeof value[0] === 'number') {
    walk(value, shape.length - 1, field);
    return out;
  }
  walk(value, 0, field);
  return out;
}

export function parseSeedBank(json: unknown, spec: GenerationSpec, file = 'seeds.json'): SeedBank {
  const r = new FieldReader(file, json);
  const bones = spec.boneChildren.length;
  const seeds = r.array('seeds', (v, field) => {
    const s = new FieldReader(file, v, field);
    const poses = flattenNumbers(s.raw('poses'), [spec.seedFrames, bones, 3], file, `${field}.poses`);
    for (let i = 0; i < poses.length; i += 3) {
      const norm = Math.hypot(poses[i], poses[i + 1], poses[i + 2]);
      if (Math.abs(norm - 1) > 1e-2) {
        const frame = Math.floor(i / 3 / bones);
        throw new SpecError(file, `${field}.poses[${frame}][${(i / 3) % bones}]`, 'a unit bone vector', `length ${norm.toFixed(4)}`);
      }
    }
    return {
      name: typeof s.raw('name') === 'string' ? s.string('name') : field,
      poses,
      rootHeightMetres: s.number('rootHeight'),
    };
  });
  if (seeds.length === 0) r.fail('seeds', 'at least one seed', seeds);
  return { seeds };
}
