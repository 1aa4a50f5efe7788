// The tempo as a step function: one segment for a steady song (librosa's global tempo,
// so the beat tracker is librosa's), several for a song whose tempo changes abruptly.
//
// The rule is conservative, because in real music the local tempogram's best lag flips
// between metrical levels (86 ↔ 172 ↔ 129 BPM in a waltz) without any change of tempo.
// A tempo counts as still in force at a point while the local tempogram keeps a peak at
// its period or at twice or half of it (within ±3%; not ×3: a 3-beat lag can match
// another tempo's 4-beat bar, as 96 and 132 BPM do) of at least SUPPORT_MIN times the
// strongest peak there. Only when that support stays below SUPPORT_MIN for
// MIN_SEGMENT_SECONDS does the tempo change: to the local tempogram's preferred tempo
// over that stretch, starting where the new tempo's support overtakes the old one's
// (the point where the centred 8 s window holds as much of each: the change itself).
// The new tempo must be steady over that stretch (interquartile ratio of the local tempi
// under 6%), within 40–250 BPM, and not the old one at another metrical level (×2, ×3,
// ×3/2 or their inverses); a segment lasts at least 6 s.
import { ANALYSIS_SAMPLE_RATE_HZ, HOP } from './constants.ts';
import { LOCAL_TEMPO_DECIMATION, MIN_LAG, TEMPOGRAM_FRAMES, lagToBpm, type TempoEstimate } from './tempo.ts';

export interface TempoSegment {
  startFrame: number;
  bpm: number;
}

const SUPPORT_MIN = 0.5;
const MIN_SEGMENT_SECONDS = 6;
const SMOOTH_SECONDS = 2;
const LAG_TOLERANCE = 0.03;
const MIN_RELATIVE_LAG = 12;
/** Tempi within this ratio (directly or at double/half) are the same tempo. */
const SAME_TEMPO_RATIO = 1.06;

/** Metrical relatives: the same tempo felt at another level (duple, triple, hemiola). */
const RELATIVES = [1, 2, 0.5, 3, 1 / 3, 1.5, 2 / 3];

function sameTempoFamily(a: number, b: number): boolean {
  return RELATIVES.some((f) => Math.max((a * f) / b, b / (a * f)) < SAME_TEMPO_RATIO);
}

/** A new segment's tempo must be one people dance to. */
const PLAUSIBLE_BPM = [40, 250] as const;

const secondsToPoints = (seconds: number): number =>
  Math.max(1, Math.round((seconds * ANALYSIS_SAMPLE_RATE_HZ) / HOP / LOCAL_TEMPO_DECIMATION));

function median(values: ArrayLike<number>, from: number, to: number): number {
  const sorted = Array.prototype.slice.call(values, from, to) as number[];
  sorted.sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  return sorted.length % 2 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
}

/** Support of `bpm` (or its double/half) at one point: its peak / the strongest peak, 0..1. */
function support(profiles: Float32Array, point: number, bpm: number): number {
  const base = point * TEMPOGRAM_FRAMES;
  let strongest = 0;
  for (let lag = MIN_LAG; lag < TEMPOGRAM_FRAMES; lag++) strongest = Math.max(strongest, profiles[base + lag]);
  if (!(strongest > 0)) return 1;
  const period = (60 * ANALYSIS_SAMPLE_RATE_HZ) / (HOP * bpm);
  let best = 0;
  for (const factor of [1, 2, 0.5]) {
    const lag0 = period * factor;
    // Short lags resolve tempo coarsely (one lag is 8% at 12 frames): relatives must be slower than ~215 BPM.
    if (factor !== 1 && lag0 < MIN_RELATIVE_LAG) continue;
    let lo = Math.ceil(lag0 * (1 - LAG_TOLERANCE));
    let hi = Math.floor(lag0 * (1 + LAG_TOLERANCE));
    if (lo > hi) lo = hi = Math.round(lag0);
    lo = Math.max(MIN_LAG, lo);
    hi = Math.min(TEMPOGRAM_FRAMES - 1, hi);
    for (let lag = lo; lag <= hi; lag++) best = Math.max(best, profiles[base + lag]);
  }
  return best / strongest;
}

function smoothedSupport(estimate: TempoEstimate, bpm: number, from: number): Float64Array {
  const points = estimate.localLags.length;
  const raw = new Float64Array(points);
  for (let p = from; p < points; p++) raw[p] = support(estimate.localProfiles, p, bpm);
  const radius = secondsToPoints(SMOOTH_SECONDS);
  const smooth = new Float64Array(points);
  for (let p = from; p < points; p++) smooth[p] = median(raw, Math.max(from, p - radius), Math.min(points, p + radius + 1));
  return smooth;
}

export function tempoSegments(estimate: TempoEstimate, frameCount: number): TempoSegment[] {
  if (estimate.globalBpm === 0) return [{ startFrame: 0, bpm: 0 }];
  const points = estimate.localLags.length;
  const minPoints = secondsToPoints(MIN_SEGMENT_SECONDS);
  const segments: { startPoint: number; bpm: number }[] = [{ startPoint: 0, bpm: estimate.globalBpm }];
  let from = 0;
  while (from < points) {
    const current = segments[segments.length - 1];
    const old = smoothedSupport(estimate, current.bpm, from);
    // First stretch of ≥ minPoints where the current tempo has lost its support.
    let runStart = -1;
    for (let p = from, length = 0; p < points; p++) {
      length = old[p] < SUPPORT_MIN ? length + 1 : 0;
      if (length >= minPoints) {
        runStart = p - length + 1;
        break;
      }
    }
    if (runStart < 0) break;
    let runEnd = runStart;
    while (runEnd < points && old[runEnd] < SUPPORT_MIN) runEnd++;
    const lags = Array.prototype.slice.call(estimate.localLags, runStart, runEnd) as number[];
    lags.sort((a, b) => a - b);
    const steady = lags[Math.floor(0.75 * (lags.length - 1))] / lags[Math.floor(0.25 * (lags.length - 1))] < SAME_TEMPO_RATIO;
    const bpm = lagToBpm(median(estimate.localLags, runStart, runEnd));
    // A change needs a steady new tempo that is not the old one at another metrical level.
    if (!steady || sameTempoFamily(bpm, current.bpm) || bpm < PLAUSIBLE_BPM[0] || bpm > PLAUSIBLE_BPM[1]) {
      from = runEnd;
      continue;
    }
    // The change: where the new tempo's support first exceeds the old's, within the 8 s window before the run.
    const fresh = smoothedSupport(estimate, bpm, from);
    let change = runStart;
    for (let p = Math.max(from, runStart - secondsToPoints(4)); p <= runStart; p++) {
      if (fresh[p] > old[p]) {
        change = p;
        break;
      }
    }
    if (change <= current.startPoint) {
      // The current tempo is unsupported from its very start (an intro): the new tempo takes
      // that stretch and the current one resumes after it.
      segments[segments.length - 1] = { startPoint: current.startPoint, bpm };
      if (runEnd < points) segments.push({ startPoint: runEnd, bpm: current.bpm });
      from = runEnd + minPoints;
      continue;
    }
    segments.push({ startPoint: change, bpm });
    // A segment lasts at least MIN_SEGMENT_SECONDS.
    from = Math.max(change + minPoints, from + 1);
  }
  return segments.map((s) => ({ startFrame: Math.min(frameCount - 1, s.startPoint * LOCAL_TEMPO_DECIMATION), bpm: s.bpm }));
}
