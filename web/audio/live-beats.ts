// The running tempo and beat estimate of live mode. Every UPDATE_FRAMES (~0.19 s) the
// whole-song rules run over the most recent stretch of the onset envelope only (the last
// 8 s, never further back than the music's start): librosa's tempo rule (tempo.ts), then
// the DP beat tracker at that tempo (beats.ts). Its last beat and the tempo give the next
// beats ahead. In the first seconds of music (1.2 to 3.5 s) the tempo comes from a short
// autocorrelation instead (provisionalTempo), so the dancer starts on it and the
// whole-song rule refines it. A beat is committed when its time comes: the committed beats are exactly
// what was predicted before the audio of that moment was heard (what the dancer used).
//
// Tempo hysteresis: the estimate flips between metrical levels (×2, ×½) in real music,
// so such a flip is ignored; any other change of more than 4% must persist for two
// updates. Silence (the level under SILENCE_DB for SILENCE_SECONDS) clears the estimate:
// the dancer idles, and starts again PROVISIONAL_MUSIC_SECONDS after the music returns.
import { ANALYSIS_SAMPLE_RATE_HZ, HOP } from './constants.ts';
import { trackBeats } from './beats.ts';
import { estimateTempo, lagToBpm } from './tempo.ts';

export const FRAME_SECONDS = HOP / ANALYSIS_SAMPLE_RATE_HZ;
const FRAME_RATE = 1 / FRAME_SECONDS;
export const UPDATE_FRAMES = 8;
/** The stretch of envelope each estimate looks at, and the history kept for it. */
export const WINDOW_SECONDS = 8;
const WINDOW_FRAMES = Math.round(WINDOW_SECONDS * FRAME_RATE);
/** Music this long before the whole-song tempo rule runs (its tempogram needs a few beats). */
export const MIN_MUSIC_SECONDS = 3.5;
/** Music this long before a provisional tempo (provisionalTempo), which the dancer starts on. */
export const PROVISIONAL_MUSIC_SECONDS = 1.2;
/** Frame level (dB re full scale) under which the room counts as silent. */
export const SILENCE_DB = -60;
export const SILENCE_SECONDS = 1;
const SILENCE_FRAMES = Math.round(SILENCE_SECONDS * FRAME_RATE);
const PREDICT_SECONDS = 8;
const TEMPO_CHANGE = 0.04;
/**
 * Updates (1.9 s) a metrical flip (×2, ×½) must persist to be taken: a first estimate
 * from a few seconds of music can take the wrong level (seen in Chromium's fake
 * microphone on tempo-jump: 185 BPM for 96), and ignoring every flip would keep it.
 */
const FLIP_UPDATES = 10;

export type LiveBeatMode = 'idle' | 'listening' | 'dancing';

export interface LiveBeatState {
  /** idle: silence; listening: music heard, too little for a tempo yet; dancing: beats known. */
  readonly mode: LiveBeatMode;
  /** Audio time of the newest envelope frame, seconds since listening started. */
  readonly nowSeconds: number;
  /** Current tempo, BPM (0 unless dancing). */
  readonly tempoBpm: number;
  /** Predicted beats after nowSeconds, ascending (empty unless dancing). */
  readonly nextBeatsSeconds: readonly number[];
  /** When the current stretch of music started (NaN in silence). */
  readonly musicStartSeconds: number;
  /** Beats committed in the last WINDOW_SECONDS, ascending. */
  readonly recentBeatsSeconds: readonly number[];
}

export class LiveBeatTracker {
  private readonly onset = new Float32Array(WINDOW_FRAMES);
  private readonly level = new Float32Array(WINDOW_FRAMES);
  /** Envelope frames taken in so far; frame f lives at ring slot f % WINDOW_FRAMES. */
  private frames = 0;
  private sinceUpdate = 0;
  private lastLoudFrame = -Infinity;
  private musicStartFrame = -1;
  private tempoBpm = 0;
  private pendingBpm = 0;
  /** Consecutive updates whose estimate was a metrical flip of the tempo held. */
  private flipUpdates = 0;
  private predicted: number[] = [];
  private readonly committed: number[] = [];
  private state: LiveBeatState = { mode: 'idle', nowSeconds: 0, tempoBpm: 0, nextBeatsSeconds: [], musicStartSeconds: Number.NaN, recentBeatsSeconds: [] };

  get current(): LiveBeatState {
    return this.state;
  }

  /** Every beat committed so far (seconds, ascending). */
  get committedBeatsSeconds(): readonly number[] {
    return this.committed;
  }

  /** Takes envelope frames (LiveFeatures' onsetMedian and levelDb); returns the state when it changed. */
  push(onsetMedian: Float32Array, levelDb: Float32Array): LiveBeatState | null {
    let updated: LiveBeatState | null = null;
    for (let i = 0; i < onsetMedian.length; i++) {
      const f = this.frames++;
      this.onset[f % WINDOW_FRAMES] = onsetMedian[i];
      this.level[f % WINDOW_FRAMES] = levelDb[i];
      if (levelDb[i] >= SILENCE_DB) {
        if (f - this.lastLoudFrame > SILENCE_FRAMES) this.musicStartFrame = f;
        this.lastLoudFrame = f;
      }
      if (++this.sinceUpdate >= UPDATE_FRAMES) {
        this.sinceUpdate = 0;
        updated = this.update();
      }
    }
    return updated;
  }

  /** Commits the predicted beats up to `nowSeconds`. */
  private commitUpTo(nowSeconds: number): void {
    const last = this.committed.length ? this.committed[this.committed.length - 1] : -Infinity;
    const minGap = this.tempoBpm > 0 ? 30 / this.tempoBpm : 0.1;
    for (const t of this.predicted) {
      if (t > nowSeconds) break;
      const previous = this.committed.length ? this.committed[this.committed.length - 1] : last;
      if (t > previous + minGap) this.committed.push(t);
    }
    this.predicted = this.predicted.filter((t) => t > nowSeconds);
  }

  private update(): LiveBeatState {
    const now = this.frames - 1;
    const nowSeconds = now * FRAME_SECONDS;
    this.commitUpTo(nowSeconds);
    const silent = now - this.lastLoudFrame > SILENCE_FRAMES;
    if (silent || this.musicStartFrame < 0) return this.publish('idle', nowSeconds);
    const from = Math.max(this.musicStartFrame, this.frames - WINDOW_FRAMES);
    const musicSeconds = (this.frames - this.musicStartFrame) * FRAME_SECONDS;
    if (musicSeconds < PROVISIONAL_MUSIC_SECONDS) return this.publish('listening', nowSeconds);
    const envelope = new Float32Array(this.frames - from);
    for (let f = from; f < this.frames; f++) envelope[f - from] = this.onset[f % WINDOW_FRAMES];
    // The same hysteresis holds between the two rules: a whole-song estimate that is a
    // metrical flip of a good provisional one (seen at 3.5 s on tempo-jump) must persist.
    const estimate = musicSeconds < MIN_MUSIC_SECONDS ? provisionalTempo(envelope.subarray(from === this.musicStartFrame ? ATTACK_FRAMES : 0)) : estimateTempo(envelope).globalBpm;
    if (!(estimate > 0)) return this.publish('listening', nowSeconds);
    this.chooseTempo(estimate);
    const beats = trackBeats(envelope, [{ startFrame: 0, bpm: this.tempoBpm }]);
    if (beats.length < 2) return this.publish('listening', nowSeconds);
    const period = 60 / this.tempoBpm;
    const anchor = beatPhase(beats, from, period);
    const next: number[] = [];
    const k0 = Math.max(1, Math.floor((nowSeconds - anchor) / period) + 1);
    for (let k = k0; anchor + k * period <= nowSeconds + PREDICT_SECONDS; k++) next.push(anchor + k * period);
    this.predicted = next;
    return this.publish('dancing', nowSeconds);
  }

  private chooseTempo(estimate: number): void {
    const current = this.tempoBpm;
    if (current === 0 || this.state.mode !== 'dancing') {
      this.tempoBpm = estimate;
      this.pendingBpm = 0;
      this.flipUpdates = 0;
      return;
    }
    const ratio = estimate / current;
    const near = (r: number, target: number): boolean => Math.abs(r / target - 1) < TEMPO_CHANGE;
    const flip = near(ratio, 2) || near(ratio, 0.5);
    this.flipUpdates = flip ? this.flipUpdates + 1 : 0;
    if (near(ratio, 1)) {
      this.tempoBpm = estimate; // small drift is followed at once
      this.pendingBpm = 0;
    } else if (flip) {
      // A metrical flip for a moment is not a change of tempo; one that persists is a correction.
      this.pendingBpm = 0;
      if (this.flipUpdates >= FLIP_UPDATES) {
        this.tempoBpm = estimate;
        this.flipUpdates = 0;
      }
    } else if (this.pendingBpm > 0 && Math.abs(estimate / this.pendingBpm - 1) < TEMPO_CHANGE) {
      this.tempoBpm = estimate;
      this.pendingBpm = 0;
    } else this.pendingBpm = estimate;
  }

  private publish(mode: LiveBeatMode, nowSeconds: number): LiveBeatState {
    if (mode !== 'dancing') {
      this.predicted = [];
      if (mode === 'idle') this.tempoBpm = 0;
    }
    this.state = {
      mode,
      nowSeconds,
      tempoBpm: mode === 'dancing' ? this.tempoBpm : 0,
      nextBeatsSeconds: [...this.predicted],
      musicStartSeconds: mode === 'idle' ? Number.NaN : this.musicStartFrame * FRAME_SECONDS,
      recentBeatsSeconds: this.committed.filter((t) => t > nowSeconds - WINDOW_SECONDS),
    };
    return this.state;
  }
}

/** Beats of the phase fit: the DP's last beat alone is unreliable (the envelope ends there). */
const PHASE_SECONDS = 5;

/**
 * The beat grid's anchor: the last DP beat moved by the median of every recent beat's
 * offset from the grid through it (beats `beats` are frames after `from`).
 */
function beatPhase(beats: Int32Array, from: number, periodSeconds: number): number {
  const times = Array.from(beats, (b) => (from + b) * FRAME_SECONDS);
  const last = times[times.length - 1];
  const offsets = times
    .filter((t) => t > last - PHASE_SECONDS)
    .map((t) => {
      const d = t - last;
      return d - Math.round(d / periodSeconds) * periodSeconds;
    })
    .sort((a, b) => a - b);
  const mid = offsets.length >> 1;
  const median = offsets.length % 2 ? offsets[mid] : 0.5 * (offsets[mid - 1] + offsets[mid]);
  return last + median;
}

/**
 * Envelope frames after the music's start left out of the provisional tempo: the attack
 * out of silence peaks as soon as the first frame's window reaches it (~1 frame before
 * the later beats' onsets peak, and 3-5 times as high), which tilted every lag to it by a
 * frame: 2.5-3 % low tempi (116.7 for 120 BPM).
 */
const ATTACK_FRAMES = 3;
/** The slowest and fastest tempo provisionalTempo looks for, BPM. */
const PROVISIONAL_BPM = { min: 70, max: 200 } as const;
/** Normalized autocorrelation a provisional tempo's peak must reach (a clear periodicity). */
const PROVISIONAL_MIN_CORRELATION = 0.3;

/**
 * A tempo from the first second or two of music, before the whole-song rule can run:
 * its tempogram's 8 s windows, padded by ramps, are mostly padding then, and its answer
 * is the prior's (143–152 BPM whatever the music). Instead: the envelope's own
 * autocorrelation (mean removed, each lag divided by its overlap), its strongest local
 * peak between 70 and 200 BPM seen at least 1.5 times, weighted by the same prior
 * around 120 BPM; 0 when no peak is clear. The dancer starts on it; the whole-song rule
 * replaces it once MIN_MUSIC_SECONDS of music is in.
 */
export function provisionalTempo(envelope: Float32Array): number {
  const n = envelope.length;
  const minLag = Math.ceil(60 / (PROVISIONAL_BPM.max * FRAME_SECONDS));
  const maxLag = Math.min(Math.floor(60 / (PROVISIONAL_BPM.min * FRAME_SECONDS)), Math.floor(n / 1.5));
  if (maxLag < minLag + 2) return 0;
  let mean = 0;
  for (let i = 0; i < n; i++) mean += envelope[i];
  mean /= n;
  const x = Float64Array.from(envelope, (v) => v - mean);
  // Lags up to twice the longest looked for: the second peak (two beats) refines the period.
  const correlation = new Float64Array(Math.min(n - 1, 2 * maxLag + 3) + 1);
  for (let lag = 0; lag < correlation.length; lag++) {
    let sum = 0;
    for (let i = 0; i + lag < n; i++) sum += x[i] * x[i + lag];
    correlation[lag] = sum / (n - lag);
  }
  if (!(correlation[0] > 0)) return 0;
  const isPeak = (lag: number): boolean => correlation[lag] >= correlation[lag - 1] && correlation[lag] >= correlation[lag + 1];
  let best = 0;
  let bestScore = -Infinity;
  for (let lag = minLag; lag <= maxLag; lag++) {
    const r = correlation[lag] / correlation[0];
    if (r < PROVISIONAL_MIN_CORRELATION || !isPeak(lag)) continue;
    const score = r * Math.exp(-0.5 * Math.log2(lagToBpm(lag) / 120) ** 2);
    if (score > bestScore) {
      bestScore = score;
      best = lag;
    }
  }
  if (best === 0) return 0;
  // Two beats' lag, where seen 1.5 times as well, halves the error of one frame's grid.
  let second = 0;
  for (let lag = 2 * best - 2; lag <= 2 * best + 2; lag++) {
    if (lag + 1 < correlation.length && lag <= n / 1.5 && isPeak(lag) && (second === 0 || correlation[lag] > correlation[second])) second = lag;
  }
  return second > 0 && correlation[second] / correlation[0] >= PROVISIONAL_MIN_CORRELATION ? lagToBpm(refinePeak(correlation, second) / 2) : lagToBpm(refinePeak(correlation, best));
}

/** A peak's lag to a fraction of a frame: the parabola through it and its neighbours. */
function refinePeak(correlation: Float64Array, lag: number): number {
  const a = correlation[lag - 1];
  const b = correlation[lag];
  const c = correlation[lag + 1];
  const curvature = a - 2 * b + c;
  const offset = curvature < 0 ? (0.5 * (a - c)) / curvature : 0;
  return lag + (Math.abs(offset) <= 0.5 ? offset : 0);
}
