// Choreography edits: at a beat, another pose than the one the networks drew. An edit
// replaces one BPS beat pose of one window; the engine (edited-dance.ts) regenerates that
// window and re-seeds the next so the join stays smooth. Edits are data: the app's URL,
// its saved edits file and `npm run dance -- --edits` all carry the same list, so the
// same song + seed + edits give the same dance everywhere.
import type { WindowGeometry } from './window.ts';

/**
 * What goes at the beat: BPS run again with another noise draw (`drawSeed` seeds the
 * draw's own mulberry32 stream), the mirrored image of the networks' own pose, or a
 * pose held literally (a locked edit carried to another seed keeps its pose this way).
 */
export type EditChoice =
  | { readonly drawSeed: number }
  | 'mirror'
  /** `pose`: bones × 3 unit bone vectors, each component stored as round(value · 32767). */
  | { readonly pose: readonly number[] };

export interface BeatEdit {
  /** The window whose beat token holds the beat (see `ownerWindow`). */
  readonly window: number;
  /** The beat's frame on the song's 10 fps motion grid. */
  readonly beatFrame: number;
  readonly choice: EditChoice;
  /** A locked edit survives "New dance" (as its literal pose). */
  readonly locked: boolean;
}

export type DanceEdits = readonly BeatEdit[];

/** The saved edits file (`Save edits` in the app, `--edits` of `npm run dance`). */
export interface EditsFile {
  readonly format: 'danceanyway-edits';
  readonly version: 1;
  readonly seed: number;
  /** Motion frames of the song the edits were made on (a check that it is the same song). */
  readonly frameCount: number;
  readonly edits: DanceEdits;
}

export const POSE_SCALE = 32767;
const MAX_DRAW_SEED = 0xffffffff;

/**
 * The window whose BPS token places the beat: the one that keeps the beat's frame after
 * its seed, `floor((f − T_S) / hop)`. Frames in the first T_S are window 0's seed pose
 * (from the seed bank), not a beat pose, so they have no owner (−1).
 */
export function ownerWindow(beatFrame: number, g: WindowGeometry): number {
  if (beatFrame < g.seedFrames) return -1;
  return Math.floor((beatFrame - g.seedFrames) / g.hopFrames);
}

export function sameChoice(a: EditChoice, b: EditChoice): boolean {
  if (a === 'mirror' || b === 'mirror') return a === b;
  if ('drawSeed' in a) return 'drawSeed' in b && a.drawSeed === b.drawSeed;
  return 'pose' in b && a.pose.length === b.pose.length && a.pose.every((v, i) => v === b.pose[i]);
}

/** `edits` with the edit at `edit.beatFrame` replaced (or added), sorted by beat frame. */
export function withEdit(edits: DanceEdits, edit: BeatEdit): DanceEdits {
  return [...edits.filter((e) => e.beatFrame !== edit.beatFrame), edit].sort((a, b) => a.beatFrame - b.beatFrame);
}

export function withoutEdit(edits: DanceEdits, beatFrame: number): DanceEdits {
  return edits.filter((e) => e.beatFrame !== beatFrame);
}

/** The noise draws offered as alternatives at a beat: fixed by seed, beat frame and slot. */
export function alternativeDrawSeeds(seed: number, beatFrame: number, count: number): number[] {
  const seeds: number[] = [];
  for (let slot = 1; slot <= count; slot++) {
    // A 32-bit integer hash (murmur3's finaliser) of the three numbers.
    let h = (Math.imul(seed >>> 0, 0x9e3779b1) ^ Math.imul(beatFrame + 1, 0x85ebca6b) ^ Math.imul(slot, 0xc2b2ae35)) >>> 0;
    h = Math.imul(h ^ (h >>> 16), 0x85ebca6b);
    h = Math.imul(h ^ (h >>> 13), 0xc2b2ae35);
    seeds.push((h ^ (h >>> 16)) >>> 0);
  }
  return seeds;
}

/** Unit bone vectors → the integer form a literal-pose choice stores. */
export function quantizePose(bones: ArrayLike<number>): number[] {
  return Array.from(bones, (v) => Math.round(Math.max(-1, Math.min(1, v)) * POSE_SCALE));
}

export function dequantizePose(pose: readonly number[]): Float32Array {
  return Float32Array.from(pose, (v) => v / POSE_SCALE);
}

class EditsError extends Error {}

function fail(where: string, what: string): never {
  throw new EditsError(`${where}: ${what}`);
}

function checkChoice(value: unknown, where: string, poseValues: number): EditChoice {
  if (value === 'mirror') return 'mirror';
  if (typeof value === 'object' && value !== null) {
    const v = value as Record<string, unknown>;
    if ('drawSeed' in v) {
      const d = v.drawSeed;
      if (typeof d !== 'number' || !Number.isInteger(d) || d < 0 || d > MAX_DRAW_SEED) fail(where, `drawSeed must be an integer in 0..${MAX_DRAW_SEED}, got ${JSON.stringify(d)}`);
      return { drawSeed: d };
    }
    if ('pose' in v) {
      const p = v.pose;
      if (!Array.isArray(p) || p.length !== poseValues) fail(where, `pose must be ${poseValues} integers (bones × 3), got ${Array.isArray(p) ? p.length : typeof p}`);
      for (const x of p) if (typeof x !== 'number' || !Number.isInteger(x) || Math.abs(x) > POSE_SCALE) fail(where, `pose values are integers in −${POSE_SCALE}..${POSE_SCALE}, got ${JSON.stringify(x)}`);
      return { pose: p as number[] };
    }
  }
  return fail(where, `choice must be "mirror", {"drawSeed": N} or {"pose": [...]}, got ${JSON.stringify(value)}`);
}

/**
 * Checks an edits list against the song: each beat frame must be a beat the networks
 * pose (a BPS token after the opening seed) and appear once; `window` must be its owner.
 */
export function checkEdits(edits: unknown, editableBeatFrames: ReadonlySet<number>, g: WindowGeometry, poseValues: number, where = 'edits'): DanceEdits {
  if (!Array.isArray(edits)) fail(where, `must be an array of edits, got ${typeof edits}`);
  const seen = new Set<number>();
  const out: BeatEdit[] = [];
  edits.forEach((raw: unknown, i) => {
    const at = `${where}[${i}]`;
    if (typeof raw !== 'object' || raw === null) fail(at, 'must be an object {window, beatFrame, choice, locked}');
    const e = raw as Record<string, unknown>;
    const f = e.beatFrame;
    if (typeof f !== 'number' || !Number.isInteger(f) || f < 0) fail(at, `beatFrame must be a frame number (integer ≥ 0), got ${JSON.stringify(f)}`);
    if (!editableBeatFrames.has(f)) {
      fail(at, `the song has no editable beat at frame ${f} (${(f / 10).toFixed(1)} s). Were these edits made on another song? Beats in the first ${g.seedFrames / 10} s cannot be edited.`);
    }
    if (seen.has(f)) fail(at, `a second edit at beat frame ${f}; keep one per beat`);
    seen.add(f);
    const window = ownerWindow(f, g);
    if (e.window !== undefined && e.window !== window) fail(at, `window ${JSON.stringify(e.window)} does not hold beat frame ${f} (window ${window} does)`);
    if (e.locked !== undefined && typeof e.locked !== 'boolean') fail(at, `locked must be true or false, got ${JSON.stringify(e.locked)}`);
    out.push({ window, beatFrame: f, choice: checkChoice(e.choice, `${at}.choice`, poseValues), locked: e.locked === true });
  });
  return out.sort((a, b) => a.beatFrame - b.beatFrame);
}

export function writeEditsFile(seed: number, frameCount: number, edits: DanceEdits): string {
  const file: EditsFile = { format: 'danceanyway-edits', version: 1, seed, frameCount, edits };
  return `${JSON.stringify(file, null, 1)}\n`;
}

/** Reads an edits file's JSON text; says what is wrong in words a user can act on. */
export function parseEditsFile(text: string, name: string): { seed: number; frameCount: number; edits: unknown } {
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch (error) {
    fail(name, `is not JSON (${(error as Error).message}); give the file the app saved with "Save edits"`);
  }
  const v = value as Partial<EditsFile> | null;
  if (typeof v !== 'object' || v === null || v.format !== 'danceanyway-edits') fail(name, 'is not a DanceAnyWay edits file (format "danceanyway-edits")');
  if (v.version !== 1) fail(name, `has version ${JSON.stringify(v.version)}; this version reads version 1`);
  if (typeof v.seed !== 'number' || !Number.isInteger(v.seed) || v.seed < 0) fail(name, `seed must be an integer ≥ 0, got ${JSON.stringify(v.seed)}`);
  if (typeof v.frameCount !== 'number' || !Number.isInteger(v.frameCount)) fail(name, `frameCount must be an integer, got ${JSON.stringify(v.frameCount)}`);
  return { seed: v.seed, frameCount: v.frameCount, edits: v.edits };
}

// URL form: edits joined by ".", each `<beatFrame>[L]<choice>` (`L` = locked), choice
// `d<drawSeed>`, `m` (mirror) or `p<base64url of the int16 little-endian pose>`.
const TOKEN = /^(\d{1,7})(L?)(?:d(\d{1,10})|(m)|p([A-Za-z0-9_-]+))$/;

function poseToBase64Url(pose: readonly number[]): string {
  const bytes = new Uint8Array(pose.length * 2);
  const view = new DataView(bytes.buffer);
  pose.forEach((v, i) => view.setInt16(i * 2, v, true));
  let binary = '';
  for (const b of bytes) binary += String.fromCharCode(b);
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

function base64UrlToPose(text: string): number[] | null {
  const binary = atob(text.replace(/-/g, '+').replace(/_/g, '/').padEnd(Math.ceil(text.length / 4) * 4, '='));
  if (binary.length % 2 !== 0) return null;
  const view = new DataView(Uint8Array.from(binary, (c) => c.charCodeAt(0)).buffer);
  return Array.from({ length: binary.length / 2 }, (_, i) => view.getInt16(i * 2, true));
}

export function editsToUrl(edits: DanceEdits): string {
  return edits
    .map((e) => {
      const c = e.choice;
      const choice = c === 'mirror' ? 'm' : 'drawSeed' in c ? `d${c.drawSeed}` : `p${poseToBase64Url(c.pose)}`;
      return `${e.beatFrame}${e.locked ? 'L' : ''}${choice}`;
    })
    .join('.');
}

/**
 * The raw edit objects of a URL value (checked against the song later, with
 * `checkEdits`), or null when the value is malformed: a bad link is ignored, not trusted.
 */
export function editsFromUrl(value: string): Array<Record<string, unknown>> | null {
  if (value === '') return [];
  const out: Array<Record<string, unknown>> = [];
  for (const token of value.split('.')) {
    const m = TOKEN.exec(token);
    if (!m) return null;
    let choice: unknown;
    if (m[3] !== undefined) choice = { drawSeed: Number(m[3]) };
    else if (m[4]) choice = 'mirror';
    else {
      let pose: number[] | null;
      try {
        pose = base64UrlToPose(m[5]);
      } catch {
        return null;
      }
      if (!pose) return null;
      choice = { pose };
    }
    out.push({ beatFrame: Number(m[1]), choice, locked: m[2] === 'L' });
  }
  return out;
}

export function isEditsError(error: unknown): error is Error {
  return error instanceof EditsError;
}
