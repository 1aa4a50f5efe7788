// Tempo map: where every beat and downbeat of a synthesized song falls, exactly.
//
// A song's tempo is a list of segments. The first segment says when beat 0 sounds
// (`startSeconds`, default 0). Each later segment starts either at a beat index of the
// running count (`startBeat`) or at a time (`startSeconds`); in both cases its first beat
// sounds exactly at its start and is a downbeat (bar counting restarts there), which is
// what an abrupt tempo change in real music looks like. A resolved map (both starts, as
// in a beats file) is accepted back when they agree. Times are in seconds, doubles.

export interface TempoSegment {
  /** Index of the segment's first beat in the whole song's beat count (0-based). */
  startBeat?: number;
  /** Time of the segment's first beat, seconds. */
  startSeconds?: number;
  bpm: number;
  beatsPerBar: number;
}

/** A segment with both starts known, as written to `<song>.beats.json`. */
export interface ResolvedTempoSegment {
  startBeat: number;
  startSeconds: number;
  bpm: number;
  beatsPerBar: number;
}

export interface BeatGrid {
  segments: ResolvedTempoSegment[];
  /** (B,) time of every beat in [0, durationSeconds), seconds, ascending. */
  beatTimesSeconds: Float64Array;
  /** (B,) position of each beat in its bar: 0 = downbeat. */
  beatInBar: Int32Array;
  /** (B,) bpm of the segment each beat belongs to. */
  beatBpm: Float64Array;
  /** Times of the beats whose beatInBar is 0, seconds. */
  downbeatTimesSeconds: Float64Array;
}

function checkSegment(segment: TempoSegment, index: number): void {
  const where = `tempo map segment ${index}`;
  if (!(segment.bpm > 0 && segment.bpm <= 400)) {
    throw new Error(`${where}: bpm must be in (0, 400], got ${segment.bpm}`);
  }
  if (!Number.isInteger(segment.beatsPerBar) || segment.beatsPerBar < 1 || segment.beatsPerBar > 16) {
    throw new Error(`${where}: beatsPerBar must be an integer 1..16, got ${segment.beatsPerBar}`);
  }
  if (index > 0 && segment.startBeat === undefined && segment.startSeconds === undefined) {
    throw new Error(`${where}: give startBeat or startSeconds`);
  }
  if (index === 0 && segment.startBeat !== undefined && segment.startBeat !== 0) {
    throw new Error(`${where}: the first segment starts at beat 0 (set startSeconds for a lead-in)`);
  }
}

/** Resolves every segment's start beat and start time; throws on a map that goes backwards. */
export function resolveTempoMap(segments: readonly TempoSegment[]): ResolvedTempoSegment[] {
  if (segments.length === 0) throw new Error('tempo map is empty: give at least one {bpm, beatsPerBar}');
  const resolved: ResolvedTempoSegment[] = [];
  segments.forEach((segment, index) => {
    checkSegment(segment, index);
    if (index === 0) {
      const startSeconds = segment.startSeconds ?? 0;
      if (!(startSeconds >= 0)) throw new Error(`tempo map segment 0: startSeconds must be ≥ 0, got ${startSeconds}`);
      resolved.push({ startBeat: 0, startSeconds, bpm: segment.bpm, beatsPerBar: segment.beatsPerBar });
      return;
    }
    const previous = resolved[index - 1];
    const previousPeriod = 60 / previous.bpm;
    let startBeat: number;
    let startSeconds: number;
    if (segment.startSeconds !== undefined) {
      startSeconds = segment.startSeconds;
      if (!(startSeconds > previous.startSeconds)) {
        throw new Error(
          `tempo map segment ${index}: startSeconds must be after ${previous.startSeconds}, got ${startSeconds}`,
        );
      }
      // Beats of the previous segment strictly before the change, then the new first beat.
      const beatsBefore = Math.ceil((startSeconds - previous.startSeconds) / previousPeriod - 1e-9);
      startBeat = previous.startBeat + Math.max(1, beatsBefore);
      // Both given (a resolved map read back from a beats file): they must agree.
      if (segment.startBeat !== undefined && segment.startBeat !== startBeat) {
        throw new Error(
          `tempo map segment ${index}: startSeconds ${startSeconds} makes the first beat number ${startBeat}, not the given startBeat ${segment.startBeat}`,
        );
      }
    } else {
      startBeat = segment.startBeat ?? 0;
      if (!Number.isInteger(startBeat) || startBeat <= previous.startBeat) {
        throw new Error(
          `tempo map segment ${index}: startBeat must be an integer after ${previous.startBeat}, got ${startBeat}`,
        );
      }
      startSeconds = previous.startSeconds + (startBeat - previous.startBeat) * previousPeriod;
    }
    resolved.push({ startBeat, startSeconds, bpm: segment.bpm, beatsPerBar: segment.beatsPerBar });
  });
  return resolved;
}

/** Every beat in [0, durationSeconds) of the tempo map. */
export function beatGrid(segments: readonly TempoSegment[], durationSeconds: number): BeatGrid {
  if (!(durationSeconds > 0)) throw new Error(`durationSeconds must be > 0, got ${durationSeconds}`);
  const resolved = resolveTempoMap(segments);
  const times: number[] = [];
  const inBar: number[] = [];
  const bpms: number[] = [];
  for (let s = 0; s < resolved.length; s++) {
    const segment = resolved[s];
    const next = resolved[s + 1];
    const period = 60 / segment.bpm;
    const endBeat = next ? next.startBeat : Number.POSITIVE_INFINITY;
    for (let k = 0; segment.startBeat + k < endBeat; k++) {
      // Multiplying from the segment start (not adding periods) keeps long songs exact.
      const t = segment.startSeconds + k * period;
      if (t >= durationSeconds) break;
      times.push(t);
      inBar.push(k % segment.beatsPerBar);
      bpms.push(segment.bpm);
    }
  }
  const beatTimesSeconds = Float64Array.from(times);
  const beatInBar = Int32Array.from(inBar);
  const downbeats = times.filter((_, i) => inBar[i] === 0);
  return {
    segments: resolved,
    beatTimesSeconds,
    beatInBar,
    beatBpm: Float64Array.from(bpms),
    downbeatTimesSeconds: Float64Array.from(downbeats),
  };
}
