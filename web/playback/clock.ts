// The song clock: which song time is audible now. The pose shown is computed from it,
// never from summed frame deltas, so the dance cannot drift from the music.
import type { Seconds } from '../motion/types.ts';

/**
 * The time source: an AudioContext satisfies it as it is. Tests pass a plain object and
 * set `currentTime` themselves, so time is driven explicitly.
 */
export interface AudioTimeSource {
  /** Seconds on the audio hardware clock; advances only while the context runs. */
  readonly currentTime: number;
  /** Seconds from the audio graph to the speaker (AudioContext.outputLatency), if known. */
  readonly outputLatency?: number;
  /** Seconds of processing latency (AudioContext.baseLatency), if known. */
  readonly baseLatency?: number;
}

export interface PlaybackClockOptions {
  /** Subtract the context's output and base latency, so the pose matches what is heard. */
  compensateLatency?: boolean;
  /** Song length, seconds: the clock stops there. Infinity when unknown. */
  durationSeconds?: Seconds;
}

/** Play / pause / seek state over an audio time source. */
export class PlaybackClock {
  readonly source: AudioTimeSource;
  private readonly compensateLatency: boolean;
  private durationSeconds: Seconds;
  private playingSince: number | null = null; // source time at which play() was called
  private offsetSeconds: Seconds = 0; // song time at playingSince (or where paused)

  constructor(source: AudioTimeSource, options: PlaybackClockOptions = {}) {
    this.source = source;
    this.compensateLatency = options.compensateLatency ?? true;
    this.durationSeconds = options.durationSeconds ?? Infinity;
  }

  get playing(): boolean {
    return this.playingSince !== null && !this.ended;
  }

  get ended(): boolean {
    return this.rawTime() >= this.durationSeconds;
  }

  setDuration(durationSeconds: Seconds): void {
    this.durationSeconds = durationSeconds;
  }

  /** Song time the listener hears now, seconds, in [0, duration]. */
  get timeSeconds(): Seconds {
    let t = this.rawTime();
    if (this.playingSince !== null && this.compensateLatency) {
      // Until the first scheduled sample reaches the speaker, hold where playback starts.
      const latency = (this.source.outputLatency ?? 0) + (this.source.baseLatency ?? 0);
      t = Math.max(t - latency, this.offsetSeconds);
    }
    return Math.min(Math.max(t, 0), this.durationSeconds);
  }

  /**
   * Song time at which audio scheduled now starts, seconds: what an AudioBufferSourceNode
   * started at `source.currentTime` must use as its offset to stay in sync with this clock.
   */
  get scheduleOffsetSeconds(): Seconds {
    return Math.min(Math.max(this.rawTime(), 0), this.durationSeconds);
  }

  /** Starts at source time `atSourceTime` (default: now), e.g. the instant audio was scheduled. */
  play(atSourceTime: number = this.source.currentTime): void {
    if (this.playingSince !== null) return;
    if (this.ended) this.offsetSeconds = 0;
    this.playingSince = atSourceTime;
  }

  pause(): void {
    if (this.playingSince === null) return;
    this.offsetSeconds = this.scheduleOffsetSeconds;
    this.playingSince = null;
  }

  /** Jumps to `timeSeconds` on the song clock, keeping the play/pause state. */
  seek(timeSeconds: Seconds, atSourceTime: number = this.source.currentTime): void {
    if (!Number.isFinite(timeSeconds)) throw new Error(`seek: time must be a finite number of seconds, got ${timeSeconds}`);
    this.offsetSeconds = Math.min(Math.max(timeSeconds, 0), this.durationSeconds);
    if (this.playingSince !== null) this.playingSince = atSourceTime;
  }

  private rawTime(): Seconds {
    if (this.playingSince === null) return this.offsetSeconds;
    return this.source.currentTime - this.playingSince + this.offsetSeconds;
  }
}
