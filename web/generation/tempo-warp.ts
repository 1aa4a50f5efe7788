// Tempo warp (spec.json `tempoWarp`, an engine switch; MODEL_CARD.md "Tempo warp"): the
// networks are run on the song as if it played at the reference tempo, and their motion is
// played back at the song's own, so a faster song gets a faster dance.
//
// The networks' step rate is their own whatever the music's tempo (the rhythm between the
// beat poses is learnt, not driven by the beats), so without the warp a song played 1.25×
// faster gets the same movement rate. With it: each beat's local tempo (from the beat
// frames around it) gives a rate r = clamp((bpm / referenceBpm)^exponent, minRate, maxRate);
// warped time τ is the integral of r over the song's 10 fps frames; the features are read
// at the real instants of the warped frames, the beats moved to round(τ(b)), the dance
// generated (windows, edits, grounding as always) on that warped grid, and every real frame
// n is read back at τ[n]. How the features are read and the motion read back are two
// switches of the spec: `features` 'nearest' takes the feature row nearest each warped
// instant ('linear', the first version, interpolates two rows: smoother onsets and deltas,
// and the networks move less on them), `readBack` 'cubic' reads the motion back through a
// Catmull-Rom spline of four warped frames ('linear' cuts the corners of the motion between
// two: slower). A song at the reference tempo (r = 1 throughout) is generated bit for bit
// as without the warp.
//
// The Python twin (models/danceanyway/eval/tempo_warp.py) does the same arithmetic, so the
// evaluation measures what the engine makes; tests/unit/generation/tempo-warp.test.ts
// checks the two agree.

export interface TempoWarpSpec {
  /** The tempo the networks are run at, beats per minute. */
  readonly referenceBpm: number;
  /** 1: the dance's rate follows the tempo in proportion; 0: no warp. */
  readonly exponent: number;
  /** Bounds of the rate r (a beat tracker's half or double tempo stays in them). */
  readonly minRate: number;
  readonly maxRate: number;
  /** Beats on each side of a beat whose intervals give its local tempo. */
  readonly spanBeats: number;
  /** How the features are read at the warped instants: the nearest row, or two rows interpolated. */
  readonly features: TempoWarpFeatures;
  /** How the motion is read back at τ[n]: Catmull-Rom through four warped frames, or linear between two. */
  readonly readBack: TempoWarpReadBack;
}

export type TempoWarpFeatures = 'nearest' | 'linear';
export type TempoWarpReadBack = 'cubic' | 'linear';
export const TEMPO_WARP_FEATURES: readonly TempoWarpFeatures[] = ['nearest', 'linear'];
export const TEMPO_WARP_READ_BACK: readonly TempoWarpReadBack[] = ['cubic', 'linear'];

export const DEFAULT_TEMPO_WARP: Readonly<TempoWarpSpec> = Object.freeze({
  referenceBpm: 87.5, // the train split's median tempo (MODEL_CARD.md "Tempo warp")
  exponent: 1,
  minRate: 0.7,
  maxRate: 1.5,
  spanBeats: 3,
  features: 'nearest',
  readBack: 'cubic',
});

export interface TempoWarp {
  /** Real frames of the song. */
  readonly realFrames: number;
  /** Frames of the warped grid the networks run on. */
  readonly warpedFrames: number;
  /** τ[n]: warped time of real frame n (τ[0] = 0, nondecreasing). */
  readonly tau: Float64Array;
  /** Each beat's rate r, in the beat frames' order. */
  readonly beatRates: Float64Array;
  /** True when r = 1 everywhere: the warped grid is the real one. */
  readonly identity: boolean;
  readonly features: TempoWarpFeatures;
  readonly readBack: TempoWarpReadBack;
}

/** Throws with the field's name when a spec's warp is out of range. */
export function checkTempoWarp(w: TempoWarpSpec, where = 'tempoWarp'): TempoWarpSpec {
  const positive = (name: keyof TempoWarpSpec): void => {
    const v = w[name];
    if (!(typeof v === 'number' && Number.isFinite(v) && v > 0)) throw new Error(`${where}.${name} must be a positive number, got ${JSON.stringify(v)}`);
  };
  positive('referenceBpm');
  positive('minRate');
  positive('maxRate');
  if (!(Number.isFinite(w.exponent) && w.exponent >= 0 && w.exponent <= 2)) throw new Error(`${where}.exponent must be in [0, 2], got ${JSON.stringify(w.exponent)}`);
  if (!(w.minRate <= 1 && w.maxRate >= 1)) throw new Error(`${where}: minRate ≤ 1 ≤ maxRate expected, got ${w.minRate} and ${w.maxRate}`);
  if (!(Number.isInteger(w.spanBeats) && w.spanBeats >= 1 && w.spanBeats <= 16)) throw new Error(`${where}.spanBeats must be an integer in 1..16, got ${JSON.stringify(w.spanBeats)}`);
  if (!TEMPO_WARP_FEATURES.includes(w.features)) throw new Error(`${where}.features must be one of ${TEMPO_WARP_FEATURES.join(', ')}, got ${JSON.stringify(w.features)}`);
  if (!TEMPO_WARP_READ_BACK.includes(w.readBack)) throw new Error(`${where}.readBack must be one of ${TEMPO_WARP_READ_BACK.join(', ')}, got ${JSON.stringify(w.readBack)}`);
  return w;
}

/** The mean of the intervals within [0.7, 1.4]× their median (a missed or an extra beat is left out). */
function localPeriod(beats: Int32Array, lo: number, hi: number): number {
  const d: number[] = [];
  for (let j = lo; j < hi; j++) d.push(beats[j + 1] - beats[j]);
  const sorted = [...d].sort((a, b) => a - b);
  const m = sorted.length;
  const median = m % 2 === 1 ? sorted[(m - 1) / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
  let sum = 0;
  let count = 0;
  for (const x of d) {
    if (x >= 0.7 * median && x <= 1.4 * median) {
      sum += x;
      count++;
    }
  }
  return sum / count;
}

/** Each beat's rate r from the tempo of the intervals around it. */
export function beatRates(beatFrames: Int32Array, fps: number, w: TempoWarpSpec): Float64Array {
  const n = beatFrames.length;
  const rates = new Float64Array(n).fill(1);
  if (n < 2 || w.exponent === 0) return rates;
  for (let i = 0; i < n; i++) {
    const lo = Math.max(0, i - w.spanBeats);
    const hi = Math.min(n - 1, i + w.spanBeats);
    const bpm = (60 * fps) / localPeriod(beatFrames, lo, hi);
    rates[i] = Math.min(w.maxRate, Math.max(w.minRate, Math.pow(bpm / w.referenceBpm, w.exponent)));
  }
  return rates;
}

/** The warp of a song of `realFrames` frames with these (sorted, distinct) beat frames. */
export function buildTempoWarp(beatFrames: Int32Array, realFrames: number, fps: number, w: TempoWarpSpec): TempoWarp {
  if (!(Number.isInteger(realFrames) && realFrames >= 1)) throw new Error(`tempo warp: realFrames must be ≥ 1, got ${realFrames}`);
  const rates = beatRates(beatFrames, fps, w);
  const n = beatFrames.length;
  // r at every real frame: piecewise linear between beats, held before the first and after the last.
  const r = new Float64Array(realFrames);
  let i = 0;
  for (let t = 0; t < realFrames; t++) {
    while (i < n && beatFrames[i] <= t) i++;
    // beats[i − 1] ≤ t < beats[i]
    if (n === 0) r[t] = 1;
    else if (i === 0) r[t] = rates[0];
    else if (i === n) r[t] = rates[n - 1];
    else {
      const a = beatFrames[i - 1];
      const b = beatFrames[i];
      const f = (t - a) / (b - a);
      r[t] = rates[i - 1] + f * (rates[i] - rates[i - 1]);
    }
  }
  const tau = new Float64Array(realFrames);
  let identity = true;
  for (let t = 0; t < realFrames; t++) if (r[t] !== 1) identity = false;
  for (let t = 1; t < realFrames; t++) tau[t] = tau[t - 1] + 0.5 * (r[t - 1] + r[t]);
  const warpedFrames = Math.ceil(tau[realFrames - 1] - 1e-9) + 1;
  return { realFrames, warpedFrames, tau, beatRates: rates, identity, features: w.features, readBack: w.readBack };
}

/** Beat frames on the warped grid: floor(τ[b] + ½), distinct. */
export function warpBeatFrames(beatFrames: Int32Array, warp: TempoWarp): Int32Array {
  const out: number[] = [];
  for (const b of beatFrames) {
    const f = Math.floor(warp.tau[b] + 0.5);
    if (f < warp.warpedFrames && (out.length === 0 || f !== out[out.length - 1])) out.push(f);
  }
  return Int32Array.from(out);
}

/**
 * Rows (D values each) of a real-grid array read at the real instants of the warped frames:
 * warped frame j is at real time t with τ(t) = j (τ linear between real frames); 'nearest'
 * takes the row nearest t (the later one at a tie), 'linear' interpolates the two around it.
 */
export function warpRows(rows: Float32Array, D: number, warp: TempoWarp): Float32Array {
  const { tau, realFrames, warpedFrames } = warp;
  if (rows.length !== realFrames * D) throw new Error(`tempo warp: ${rows.length} values, expected ${realFrames} × ${D}`);
  const out = new Float32Array(warpedFrames * D);
  let n = 0;
  for (let j = 0; j < warpedFrames; j++) {
    while (n + 1 < realFrames && tau[n + 1] <= j) n++;
    // τ[n] ≤ j < τ[n + 1] (or n is the last frame)
    const f = n + 1 < realFrames ? (j - tau[n]) / (tau[n + 1] - tau[n]) : 0;
    const a = n * D;
    const b = Math.min(n + 1, realFrames - 1) * D;
    if (warp.features === 'nearest') {
      const from = f >= 0.5 ? b : a;
      out.set(rows.subarray(from, from + D), j * D);
    } else {
      for (let d = 0; d < D; d++) out[j * D + d] = (1 - f) * rows[a + d] + f * rows[b + d];
    }
  }
  return out;
}

/**
 * The warped frames real frame n is read from and their weights, at τ[n] = j0 + f: 'linear'
 * j0 and j0 + 1 with 1 − f and f; 'cubic' j0 − 1 … j0 + 2 with the Catmull-Rom weights
 * (through the warped frames: at f = 0 frame j0 itself). Indices are clamped to the grid.
 */
function readBackTaps(warp: TempoWarp, n: number, idx: Int32Array, w: Float64Array): number {
  const last = warp.warpedFrames - 1;
  const t = warp.tau[n];
  const j0 = Math.min(Math.floor(t), last);
  const f = t - j0;
  if (warp.readBack === 'linear') {
    idx[0] = j0;
    idx[1] = Math.min(j0 + 1, last);
    w[0] = 1 - f;
    w[1] = f;
    return 2;
  }
  const f2 = f * f;
  const f3 = f2 * f;
  idx[0] = Math.max(j0 - 1, 0);
  idx[1] = j0;
  idx[2] = Math.min(j0 + 1, last);
  idx[3] = Math.min(j0 + 2, last);
  w[0] = 0.5 * (-f + 2 * f2 - f3);
  w[1] = 0.5 * (2 - 5 * f2 + 3 * f3);
  w[2] = 0.5 * (f + 4 * f2 - 3 * f3);
  w[3] = 0.5 * (f3 - f2);
  return 4;
}

/** Warped frames a read-back reaches before and after floor(τ[n]). */
function reach(warp: TempoWarp): { behind: number; ahead: number } {
  return warp.readBack === 'cubic' ? { behind: 1, ahead: 2 } : { behind: 0, ahead: 1 };
}

/**
 * Real frames [from, to) of `out` (stride values per frame) read from the warped frames
 * of `warped` at τ[n] (the warp's read-back).
 */
export function unwarpRows(warped: Float32Array, out: Float32Array, stride: number, warp: TempoWarp, from: number, to: number): void {
  const idx = new Int32Array(4);
  const w = new Float64Array(4);
  for (let n = from; n < to; n++) {
    const taps = readBackTaps(warp, n, idx, w);
    for (let d = 0; d < stride; d++) {
      let v = 0;
      for (let k = 0; k < taps; k++) v += w[k] * warped[idx[k] * stride + d];
      out[n * stride + d] = v;
    }
  }
}

/** What unwarpFrames needs of the skeleton. */
export interface WarpSkeleton {
  readonly parents: readonly number[];
  /** Bone b ends at joint boneChildren[b]. */
  readonly boneChildren: readonly number[];
  readonly boneLengthsMetres: readonly number[];
  /** Foot points (heels, toes): the lowest of them stands where the warped frames' did. */
  readonly feet: readonly number[];
}

/** Joints parents first (the root, then breadth first), and each joint's bone index (−1 at the root). */
function treeOrder(sk: WarpSkeleton): { order: number[]; boneOf: Int32Array } {
  const J = sk.parents.length;
  const boneOf = new Int32Array(J).fill(-1);
  sk.boneChildren.forEach((c, b) => {
    boneOf[c] = b;
  });
  const order = [sk.parents.indexOf(-1)];
  for (let i = 0; i < order.length; i++) {
    for (let j = 0; j < J; j++) if (sk.parents[j] === order[i]) order.push(j);
  }
  return { order, boneOf };
}

/**
 * Real frames [from, to) of `out` (joints × 3 positions per frame) from the warped frames
 * of `warped`, at τ[n] (the warp's read-back, linear or cubic): the root read back, each
 * bone's vector read back and scaled to its length (so the rig's bones keep their lengths,
 * as in BVH and GLB), and the frame moved up or down so that its lowest foot point is where
 * the linear interpolation of the two warped frames' lowest foot points around τ[n] is (on
 * the floor where both stand on it).
 */
export function unwarpFrames(warped: Float32Array, out: Float32Array, sk: WarpSkeleton, warp: TempoWarp, from: number, to: number): void {
  const J = sk.parents.length;
  const J3 = J * 3;
  const last = warp.warpedFrames - 1;
  const { order, boneOf } = treeOrder(sk);
  const root = order[0];
  const frame = new Float64Array(J3);
  const idx = new Int32Array(4);
  const w = new Float64Array(4);
  const lowest = (p: ArrayLike<number>, o: number): number => {
    let y = Number.POSITIVE_INFINITY;
    for (const j of sk.feet) y = Math.min(y, p[o + j * 3 + 1]);
    return y;
  };
  for (let n = from; n < to; n++) {
    const taps = readBackTaps(warp, n, idx, w);
    const t = warp.tau[n];
    const j0 = Math.min(Math.floor(t), last);
    const f = t - j0;
    const a = j0 * J3;
    const b = Math.min(j0 + 1, last) * J3;
    for (let d = 0; d < 3; d++) {
      let v = 0;
      for (let k = 0; k < taps; k++) v += w[k] * warped[idx[k] * J3 + root * 3 + d];
      frame[root * 3 + d] = v;
    }
    for (let i = 1; i < order.length; i++) {
      const c = order[i];
      const p = sk.parents[c];
      let vx = 0;
      let vy = 0;
      let vz = 0;
      for (let k = 0; k < taps; k++) {
        const o = idx[k] * J3;
        vx += w[k] * (warped[o + c * 3] - warped[o + p * 3]);
        vy += w[k] * (warped[o + c * 3 + 1] - warped[o + p * 3 + 1]);
        vz += w[k] * (warped[o + c * 3 + 2] - warped[o + p * 3 + 2]);
      }
      let len = Math.hypot(vx, vy, vz);
      if (!(len > 1e-9)) {
        // The read-back cancelled the bone (opposite directions): the earlier frame's bone.
        vx = warped[a + c * 3] - warped[a + p * 3];
        vy = warped[a + c * 3 + 1] - warped[a + p * 3 + 1];
        vz = warped[a + c * 3 + 2] - warped[a + p * 3 + 2];
        len = Math.max(Math.hypot(vx, vy, vz), 1e-9);
      }
      const scale = sk.boneLengthsMetres[boneOf[c]] / len;
      frame[c * 3] = frame[p * 3] + vx * scale;
      frame[c * 3 + 1] = frame[p * 3 + 1] + vy * scale;
      frame[c * 3 + 2] = frame[p * 3 + 2] + vz * scale;
    }
    const shift = (1 - f) * lowest(warped, a) + f * lowest(warped, b) - lowest(frame, 0);
    for (let j = 0; j < J; j++) {
      out[n * J3 + j * 3] = frame[j * 3];
      out[n * J3 + j * 3 + 1] = frame[j * 3 + 1] + shift;
      out[n * J3 + j * 3 + 2] = frame[j * 3 + 2];
    }
  }
}

/** How many leading real frames depend only on warped frames [0, warpedDone). */
export function realFramesDone(warp: TempoWarp, warpedDone: number): number {
  if (warpedDone >= warp.warpedFrames) return warp.realFrames;
  const { ahead } = reach(warp);
  let n = 0;
  while (n < warp.realFrames && Math.floor(warp.tau[n]) + ahead < warpedDone) n++;
  return n;
}

/** The real frames that read any of warped frames [start, end): [first, last + 1). */
export function realRangeOf(warp: TempoWarp, start: number, end: number): { startFrame: number; frameCount: number } {
  const { behind, ahead } = reach(warp);
  let first = 0;
  while (first < warp.realFrames && Math.floor(warp.tau[first]) + ahead < start) first++;
  let stop = first;
  while (stop < warp.realFrames && Math.floor(warp.tau[stop]) - behind < end) stop++;
  return { startFrame: first, frameCount: stop - first };
}
