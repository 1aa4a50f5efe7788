// Beat tracking by dynamic programming (Ellis 2007), as librosa.beat.beat_track
// implements it (librosa 0.11, including its time-varying-tempo path): normalize the
// onset envelope by its standard deviation, smooth it with a Gaussian of ±1 beat period
// (the "local score"), then
//   cumscore[i] = localscore[i] + max_{loc ∈ [i − 2P_i, i − round(P_i/2)]} cumscore[loc] − tightness · (log(i − loc) − log P_i)²
// with P_i the period (frames per beat) in force at frame i, pick the last beat among the
// strong local maxima of cumscore, backtrack, and trim weak leading/trailing beats.
// The period comes from the tempo segments (tempo.ts): one for a steady song (then this
// is librosa's tracker exactly), a step function for a song whose tempo changes.
import { ANALYSIS_SAMPLE_RATE_HZ, HOP } from './constants.ts';
import type { TempoSegment } from './tempo-segments.ts';

export const TIGHTNESS = 100;

/** numpy's round: halves go to the even neighbour. */
export function roundHalfEven(x: number): number {
  const r = Math.round(x);
  return Math.abs(x - Math.trunc(x)) === 0.5 && r % 2 !== 0 ? r - 1 : r;
}

/** (frames,) frames per beat at each frame, from the tempo segments. */
export function framesPerBeat(segments: readonly TempoSegment[], frames: number): Float64Array {
  const period = new Float64Array(frames);
  const frameRate = ANALYSIS_SAMPLE_RATE_HZ / HOP;
  for (let s = 0; s < segments.length; s++) {
    const end = s + 1 < segments.length ? segments[s + 1].startFrame : frames;
    period.fill(roundHalfEven((frameRate * 60) / segments[s].bpm), segments[s].startFrame, end);
  }
  return period;
}

function localScore(onset: Float32Array, period: Float64Array): Float64Array {
  const n = onset.length;
  let mean = 0;
  for (let i = 0; i < n; i++) mean += onset[i];
  mean /= n;
  let variance = 0;
  for (let i = 0; i < n; i++) variance += (onset[i] - mean) ** 2;
  const std = Math.sqrt(variance / Math.max(1, n - 1));
  const scale = 1 / (std + 2.2250738585072014e-308);
  const score = new Float64Array(n);
  let window = new Float64Array(0);
  let windowPeriod = -1;
  for (let i = 0; i < n; i++) {
    const p = period[i];
    if (p !== windowPeriod) {
      window = new Float64Array(2 * p + 1);
      for (let k = -p; k <= p; k++) window[k + p] = Math.exp(-0.5 * ((k * 32) / p) ** 2);
      windowPeriod = p;
    }
    const K = window.length;
    const halfK = K >> 1;
    let acc = 0;
    for (let k = Math.max(0, i + halfK - n + 1); k < Math.min(i + halfK, K); k++) acc += window[k] * onset[i + halfK - k];
    score[i] = acc * scale;
  }
  return score;
}

function dynamicProgram(score: Float64Array, period: Float64Array, tightness: number): { backlink: Int32Array; cumscore: Float64Array } {
  const n = score.length;
  const backlink = new Int32Array(n);
  const cumscore = new Float64Array(n);
  let max = -Infinity;
  for (let i = 0; i < n; i++) if (score[i] > max) max = score[i];
  const threshold = 0.01 * max;
  let firstBeat = true;
  for (let i = 0; i < n; i++) {
    const p = period[i];
    const logP = Math.log(p);
    let best = -Infinity;
    let location = -1;
    const from = i - roundHalfEven(p / 2);
    const to = i - 2 * p; // inclusive
    for (let loc = from; loc >= to; loc--) {
      if (loc < 0) break;
      const d = Math.log(i - loc) - logP;
      const candidate = cumscore[loc] - tightness * d * d;
      if (candidate > best) {
        best = candidate;
        location = loc;
      }
    }
    cumscore[i] = location >= 0 ? score[i] + best : score[i];
    if (firstBeat && score[i] < threshold) backlink[i] = -1;
    else {
      backlink[i] = location;
      firstBeat = false;
    }
  }
  return { backlink, cumscore };
}

function lastBeat(cumscore: Float64Array): number {
  const n = cumscore.length;
  const isMax = (i: number): boolean =>
    cumscore[i] > (i > 0 ? cumscore[i - 1] : cumscore[i]) && cumscore[i] >= (i < n - 1 ? cumscore[i + 1] : cumscore[i]);
  const maxima: number[] = [];
  for (let i = 0; i < n; i++) if (isMax(i)) maxima.push(cumscore[i]);
  if (maxima.length === 0) return n - 1;
  maxima.sort((a, b) => a - b);
  const mid = maxima.length >> 1;
  const median = maxima.length % 2 ? maxima[mid] : 0.5 * (maxima[mid - 1] + maxima[mid]);
  const threshold = 0.5 * median;
  for (let i = n - 1; i >= 0; i--) if (isMax(i) && cumscore[i] >= threshold) return i;
  return n - 1;
}

function trimBeats(score: Float64Array, beats: number[]): number[] {
  // librosa: convolve(localscore[beats], hanning(5))[2 : len(localscore) + 2], i.e. the
  // full convolution minus its first two samples (so two tail samples stay in the rms).
  const w = [0, 0.5, 1, 0.5, 0];
  const values = beats.map((b) => score[b]);
  const full = new Float64Array(values.length + w.length - 1);
  for (let i = 0; i < values.length; i++) for (let k = 0; k < w.length; k++) full[i + k] += values[i] * w[k];
  const smooth = full.subarray(2, Math.min(full.length, score.length + 2));
  let sumSquares = 0;
  for (let i = 0; i < smooth.length; i++) sumSquares += smooth[i] * smooth[i];
  const threshold = smooth.length > 0 ? 0.5 * Math.sqrt(sumSquares / smooth.length) : 0;
  let first = 0;
  while (first < score.length && score[first] <= threshold) first++;
  let last = score.length - 1;
  while (last >= 0 && score[last] <= threshold) last--;
  return beats.filter((b) => b >= first && b <= last);
}

/** Beat frames (ascending) of an onset envelope (frames,); none when it is all zeros. */
export function trackBeats(onset: Float32Array, segments: readonly TempoSegment[], tightness: number = TIGHTNESS): Int32Array {
  const n = onset.length;
  let any = false;
  for (let i = 0; i < n && !any; i++) any = onset[i] !== 0;
  if (!any || segments.some((s) => !(s.bpm > 0))) return new Int32Array(0);
  const period = framesPerBeat(segments, n);
  const score = localScore(onset, period);
  const { backlink, cumscore } = dynamicProgram(score, period, tightness);
  const beats: number[] = [];
  for (let i = lastBeat(cumscore); i >= 0; i = backlink[i]) beats.push(i);
  beats.reverse();
  return Int32Array.from(trimBeats(score, beats));
}
