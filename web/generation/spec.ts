// spec.json: the contract between the Python export and this engine (docs/ARCHITECTURE.md
// "Models"). Everything that comes in is `unknown` and is checked here, with errors that
// name the file, the field, what was expected and what was found.

import type { FootShapeSpec } from '../motion/foot-shape.ts';
import { checkTempoWarp, TEMPO_WARP_FEATURES, TEMPO_WARP_READ_BACK, type TempoWarpFeatures, type TempoWarpReadBack, type TempoWarpSpec } from './tempo-warp.ts';

export type ModelName = 'bps' | 'rps' | 'traj';
export const MODEL_NAMES: readonly ModelName[] = Object.freeze(['bps', 'rps', 'traj']);

export type TensorDtype = 'float32' | 'int64';
/** A dimension: a fixed size, or a name for a dynamic one (the batch, "B"). */
export type Dim = number | string;

export interface TensorSpec {
  readonly name: string;
  readonly dtype: TensorDtype;
  readonly shape: readonly Dim[];
}

export interface ModelFileSpec {
  readonly file: string;
  readonly sha256: string;
  readonly bytes: number;
  readonly inputs: readonly TensorSpec[];
  readonly outputs: readonly TensorSpec[];
}

export interface FeatureSpec {
  readonly sampleRateHz: number;
  readonly hop: number;
  readonly frameSize: number;
  readonly layout: readonly { readonly name: string; readonly offset: number; readonly size: number }[];
  /** Per-dimension normalization (baked into the graphs; recorded for reference). */
  readonly mean: readonly number[];
  readonly std: readonly number[];
}

export interface GenerationSpec {
  readonly version: string | number;
  readonly createdAt: string;
  readonly fps: number;
  readonly windowFrames: number;
  readonly seedFrames: number;
  readonly hopFrames: number;
  readonly maxBeats: number;
  readonly joints: readonly string[];
  readonly parents: readonly number[];
  readonly boneChildren: readonly number[];
  readonly boneLengths: readonly number[];
  readonly leftRight: readonly (readonly [number, number])[];
  readonly feature: FeatureSpec;
  /** Noise widths: N_b per beat token, N_r per frame. */
  readonly noise: { readonly bps: number; readonly rps: number };
  readonly models: Readonly<Record<ModelName, ModelFileSpec>>;
  readonly training: unknown;
  /** The capture's foot ranges the engine keeps the feet in (motion/foot-shape.ts); absent: feet as predicted. */
  readonly footShape?: FootShapeSpec;
  /** Run the networks at a reference tempo and play the motion at the song's (tempo-warp.ts); absent: no warp. */
  readonly tempoWarp?: TempoWarpSpec;
  /**
   * Key poses per beat interval (window.ts keyFrames): 1 = at the beats (the paper's), 2 =
   * at the beats and half-way between each two. Absent: 1.
   */
  readonly keySubdivision?: 1 | 2;
  /**
   * RPS is given every keyStride-th key pose after the seed (window.ts fillRepletionInput;
   * BPS still reads every beat), for an RPS trained with loss.rps_key_thin. Absent: 1.
   */
  readonly keyStride?: number;
}

/** Raised for any spec, seed bank or model file that does not match the contract. */
export class SpecError extends Error {
  constructor(
    readonly file: string,
    readonly field: string,
    readonly expected: string,
    readonly actual: string,
  ) {
    super(`${file}: field "${field}": expected ${expected}, got ${actual}`);
    this.name = 'SpecError';
  }
}

export function describe(value: unknown): string {
  if (value === undefined) return 'nothing (missing)';
  if (Array.isArray(value)) return `an array of length ${value.length}`;
  if (typeof value === 'string') return `"${value.length > 60 ? `${value.slice(0, 60)}…` : value}"`;
  if (value === null || typeof value === 'object') return value === null ? 'null' : 'an object';
  return `${typeof value} ${String(value)}`;
}

/** Reads fields of an untrusted JSON object, throwing SpecError with the field's path. */
export class FieldReader {
  constructor(
    readonly file: string,
    private readonly value: unknown,
    readonly path = '',
  ) {}

  private at(key: string): string {
    return this.path ? `${this.path}.${key}` : key;
  }

  fail(field: string, expected: string, actual: unknown): never {
    throw new SpecError(this.file, field, expected, describe(actual));
  }

  raw(key: string): unknown {
    if (this.value === null || typeof this.value !== 'object' || Array.isArray(this.value)) {
      this.fail(this.path || '(top level)', 'an object', this.value);
    }
    return (this.value as Record<string, unknown>)[key];
  }

  object(key: string): FieldReader {
    const v = this.raw(key);
    if (v === null || typeof v !== 'object' || Array.isArray(v)) this.fail(this.at(key), 'an object', v);
    return new FieldReader(this.file, v, this.at(key));
  }

  string(key: string): string {
    const v = this.raw(key);
    if (typeof v !== 'string') this.fail(this.at(key), 'a string', v);
    return v;
  }

  number(key: string, check?: { integer?: boolean; min?: number }): number {
    const v = this.raw(key);
    if (typeof v !== 'number' || !Number.isFinite(v)) this.fail(this.at(key), 'a finite number', v);
    if (check?.integer && !Number.isInteger(v)) this.fail(this.at(key), 'an integer', v);
    if (check?.min !== undefined && v < check.min) this.fail(this.at(key), `a number ≥ ${check.min}`, v);
    return v;
  }

  /** An array of `length` (if given) items, each read by `item`. */
  array<T>(key: string, item: (value: unknown, field: string) => T, length?: number): T[] {
    const v = this.raw(key);
    const field = this.at(key);
    if (!Array.isArray(v)) this.fail(field, length === undefined ? 'an array' : `an array of length ${length}`, v);
    if (length !== undefined && v.length !== length) this.fail(field, `an array of length ${length}`, v);
    return v.map((x, i) => item(x, `${field}[${i}]`));
  }

  numbers(key: string, length?: number, integer = false): number[] {
    return this.array(
      key,
      (x, field) => {
        if (typeof x !== 'number' || !Number.isFinite(x) || (integer && !Number.isInteger(x))) {
          this.fail(field, integer ? 'an integer' : 'a finite number', x);
        }
        return x;
      },
      length,
    );
  }

  strings(key: string, length?: number): string[] {
    return this.array(
      key,
      (x, field) => {
        if (typeof x !== 'string') this.fail(field, 'a string', x);
        return x;
      },
      length,
    );
  }
}

function readTensorSpec(file: string, value: unknown, field: string): TensorSpec {
  const r = new FieldReader(file, value, field);
  const text = r.string('dtype');
  if (text !== 'float32' && text !== 'int64') return r.fail(`${field}.dtype`, '"float32" or "int64"', text);
  const dtype: TensorDtype = text;
  const shape = r.array('shape', (d, f): Dim => {
    if (typeof d === 'string' || (typeof d === 'number' && Number.isInteger(d) && d > 0)) return d;
    return r.fail(f, 'a positive integer or a dynamic dimension name', d);
  });
  return { name: r.string('name'), dtype, shape };
}

function readModelFile(r: FieldReader): ModelFileSpec {
  const sha256 = r.string('sha256').toLowerCase();
  if (!/^[0-9a-f]{64}$/.test(sha256)) r.fail(`${r.path}.sha256`, '64 hexadecimal digits', sha256);
  return {
    file: r.string('file'),
    sha256,
    bytes: r.number('bytes', { integer: true, min: 1 }),
    inputs: r.array('inputs', (v, f) => readTensorSpec(r.file, v, f)),
    outputs: r.array('outputs', (v, f) => readTensorSpec(r.file, v, f)),
  };
}

/** The inputs and outputs each network must have, in the spec's own sizes. */
export function expectedModelIO(spec: GenerationSpec): Record<ModelName, { inputs: TensorSpec[]; outputs: TensorSpec[] }> {
  const T = spec.windowFrames;
  const S = spec.seedFrames;
  const K = spec.maxBeats;
  const bones = spec.boneChildren.length;
  const d = featureDim(spec.feature);
  const f = (name: string, ...shape: Dim[]): TensorSpec => ({ name, dtype: 'float32', shape: ['B', ...shape] });
  return {
    bps: {
      inputs: [
        f('audio', T, d),
        { name: 'beat_frames', dtype: 'int64', shape: ['B', K] },
        f('beat_mask', K),
        f('seed_poses', S, bones, 3),
        f('seed_beat_mask', K),
        f('noise', K, spec.noise.bps),
      ],
      outputs: [f('beat_poses', K, bones, 3)],
    },
    rps: {
      inputs: [f('audio', T, d), f('poses', T, bones, 3), f('pose_mask', T), f('noise', T, spec.noise.rps)],
      outputs: [f('poses_out', T, bones, 3)],
    },
    traj: { inputs: [f('poses', T, bones, 3)], outputs: [f('root_disp', T, 3)] },
  };
}

export function featureDim(feature: FeatureSpec): number {
  return feature.layout.reduce((sum, part) => sum + part.size, 0);
}

const shapeText = (shape: readonly Dim[]): string => `[${shape.map((d) => (typeof d === 'string' ? `"${d}"` : d)).join(', ')}]`;

/**
 * Compares declared tensors with what they must be. A string dimension matches any
 * string (dynamic dimensions may be named differently); numbers must be equal.
 */
export function checkTensorList(
  file: string,
  field: string,
  expected: readonly TensorSpec[],
  actual: readonly TensorSpec[],
): void {
  const names = (list: readonly TensorSpec[]): string => list.map((t) => t.name).join(', ');
  if (expected.length !== actual.length || expected.some((t, i) => t.name !== actual[i].name)) {
    throw new SpecError(file, field, `tensors [${names(expected)}]`, `[${names(actual)}]`);
  }
  expected.forEach((want, i) => {
    const got = actual[i];
    const at = `${field}[${i}] (${want.name})`;
    if (want.dtype !== got.dtype) throw new SpecError(file, `${at}.dtype`, want.dtype, got.dtype);
    const same =
      want.shape.length === got.shape.length &&
      want.shape.every((d, k) => (typeof d === 'string' ? typeof got.shape[k] === 'string' : d === got.shape[k]));
    if (!same) throw new SpecError(file, `${at}.shape`, shapeText(want.shape), shapeText(got.shape));
  });
}

function readFootShape(r: FieldReader): FootShapeSpec {
  const [least, most] = r.numbers('footAngleDeg', 2);
  if (!(least > 0 && least <= most && most < 180)) r.fail(`${r.path}.footAngleDeg`, 'degrees [least, most] with 0 < least ≤ most < 180', `[${least}, ${most}]`);
  const minShinSoleDeg = r.number('minShinSoleDeg', { min: 0 });
  if (minShinSoleDeg >= 180) r.fail(`${r.path}.minShinSoleDeg`, 'degrees below 180', minShinSoleDeg);
  return { footAngleDeg: [least, most], minShinSoleDeg };
}

/** A string field that must be one of `allowed`; absent: `absent` (a spec written before the field). */
function oneOf<T extends string>(r: FieldReader, key: string, allowed: readonly T[], absent: T): T {
  if (r.raw(key) === undefined) return absent;
  const v = r.string(key);
  if (!(allowed as readonly string[]).includes(v)) r.fail(r.path ? `${r.path}.${key}` : key, `one of ${allowed.join(', ')}`, v);
  return v as T;
}

function readTempoWarp(r: FieldReader): TempoWarpSpec {
  const w = {
    referenceBpm: r.number('referenceBpm', { min: 1 }),
    exponent: r.number('exponent', { min: 0 }),
    minRate: r.number('minRate', { min: 0 }),
    maxRate: r.number('maxRate', { min: 0 }),
    spanBeats: r.number('spanBeats', { integer: true, min: 1 }),
    // Sets exported before these switches read two feature rows and the motion back linearly.
    features: oneOf<TempoWarpFeatures>(r, 'features', TEMPO_WARP_FEATURES, 'linear'),
    readBack: oneOf<TempoWarpReadBack>(r, 'readBack', TEMPO_WARP_READ_BACK, 'linear'),
  };
  try {
    return checkTempoWarp(w, r.path);
  } catch (error) {
    return r.fail(r.path, 'a tempo warp with 0 < minRate ≤ 1 ≤ maxRate, exponent in [0, 2], spanBeats 1..16', (error as Error).message);
  }
}

/** Parses and checks spec.json. `file` names the source in error messages. */
export function parseGenerationSpec(json: unknown, file = 'spec.json'): GenerationSpec {
  const r = new FieldReader(file, json);
  const joints = r.strings('joints');
  const J = joints.length;
  const parents = r.numbers('parents', J, true);
  const roots = parents.filter((p) => p === -1).length;
  if (roots !== 1) r.fail('parents', 'exactly one root (-1)', `${roots} roots`);
  parents.forEach((p, j) => {
    if (p < -1 || p >= J || p === j) r.fail(`parents[${j}]`, `-1 or a joint index in 0..${J - 1} other than ${j}`, p);
  });
  const boneChildren = r.numbers('boneChildren', J - 1, true);
  const expectedChildren = parents.flatMap((p, j) => (p >= 0 ? [j] : []));
  boneChildren.forEach((c, b) => {
    if (c !== expectedChildren[b]) r.fail(`boneChildren[${b}]`, `${expectedChildren[b]} (non-root joints in index order)`, c);
  });
  const boneLengths = r.numbers('boneLengths', J - 1);
  boneLengths.forEach((l, b) => {
    if (!(l > 0)) r.fail(`boneLengths[${b}]`, 'a positive length in metres', l);
  });
  const fr = r.object('feature');
  const layout = fr.array('layout', (v, f) => {
    const part = new FieldReader(file, v, f);
    return {
      name: part.string('name'),
      offset: part.number('offset', { integer: true, min: 0 }),
      size: part.number('size', { integer: true, min: 1 }),
    };
  });
  const dims = layout.reduce((s, p) => s + p.size, 0);
  const feature: FeatureSpec = {
    sampleRateHz: fr.number('sampleRateHz', { min: 1 }),
    hop: fr.number('hop', { integer: true, min: 1 }),
    frameSize: fr.number('frameSize', { integer: true, min: 1 }),
    layout,
    mean: fr.numbers('mean', dims),
    std: fr.numbers('std', dims),
  };
  const nr = r.object('noise');
  const mr = r.object('models');
  const models = {} as Record<ModelName, ModelFileSpec>;
  for (const name of MODEL_NAMES) models[name] = readModelFile(mr.object(name));
  const spec: GenerationSpec = {
    version: typeof r.raw('version') === 'number' ? r.number('version') : r.string('version'),
    createdAt: r.string('createdAt'),
    fps: r.number('fps', { min: 1 }),
    windowFrames: r.number('windowFrames', { integer: true, min: 2 }),
    seedFrames: r.number('seedFrames', { integer: true, min: 1 }),
    hopFrames: r.number('hopFrames', { integer: true, min: 1 }),
    maxBeats: r.number('maxBeats', { integer: true, min: 1 }),
    joints,
    parents,
    boneChildren,
    boneLengths,
    leftRight: r.array('leftRight', (v, f): [number, number] => {
      if (!Array.isArray(v) || v.length !== 2 || !v.every((j) => Number.isInteger(j) && j >= 0 && j < J)) {
        return r.fail(f, 'a pair of joint indices', v);
      }
      return [v[0] as number, v[1] as number];
    }),
    feature,
    noise: { bps: nr.number('bps', { integer: true, min: 1 }), rps: nr.number('rps', { integer: true, min: 1 }) },
    models,
    training: r.raw('training'),
    ...(r.raw('footShape') === undefined ? {} : { footShape: readFootShape(r.object('footShape')) }),
    ...(r.raw('tempoWarp') === undefined ? {} : { tempoWarp: readTempoWarp(r.object('tempoWarp')) }),
    ...(r.raw('keySubdivision') === undefined ? {} : { keySubdivision: readKeySubdivision(r) }),
    ...(r.raw('keyStride') === undefined ? {} : { keyStride: r.number('keyStride', { integer: true, min: 1 }) }),
  };
  // Windows tile the song only if each new window adds exactly its non-seed frames.
  if (spec.hopFrames !== spec.windowFrames - spec.seedFrames) {
    r.fail('hopFrames', `windowFrames − seedFrames = ${spec.windowFrames - spec.seedFrames}`, spec.hopFrames);
  }
  const io = expectedModelIO(spec);
  for (const name of MODEL_NAMES) {
    checkTensorList(file, `models.${name}.inputs`, io[name].inputs, models[name].inputs);
    checkTensorList(file, `models.${name}.outputs`, io[name].outputs, models[name].outputs);
  }
  return spec;
}

function readKeySubdivision(r: FieldReader): 1 | 2 {
  const v = r.number('keySubdivision', { integer: true, min: 1 });
  if (v > 2) r.fail('keySubdivision', '1 (key poses at the beats) or 2 (and half-way between them)', v);
  return v as 1 | 2;
}

/** Lowercase hex SHA-256 of some bytes (Web Crypto: browsers, workers and Node ≥ 20). */
export async function sha256Hex(bytes: Uint8Array): Promise<string> {
  // Web Crypto refuses views of shared memory; model bytes never are, but copy if so.
  const view = bytes.buffer instanceof ArrayBuffer ? (bytes as Uint8Array<ArrayBuffer>) : new Uint8Array(bytes);
  const digest = await crypto.subtle.digest('SHA-256', view);
  return Array.from(new Uint8Array(digest), (b) => b.toString(16).padStart(2, '0')).join('');
}

/** Throws SpecError unless `bytes` is exactly the file the spec describes. */
export async function verifyModelBytes(name: ModelName, entry: ModelFileSpec, bytes: Uint8Array): Promise<void> {
  if (bytes.byteLength !== entry.bytes) {
    throw new SpecError(entry.file, `models.${name}.bytes`, `${entry.bytes} bytes`, `${bytes.byteLength} bytes (truncated or wrong file?)`);
  }
  const actual = await sha256Hex(bytes);
  if (actual !== entry.sha256) {
    throw new SpecError(entry.file, `models.${name}.sha256`, entry.sha256, `${actual} (corrupt or different model file)`);
  }
}
