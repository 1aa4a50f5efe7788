// Live mode's analysis, as the analysis worker runs it for one Listen: microphone
// samples at the device's rate → our streaming resampler (chunking-independent, as for
// files) → LiveFeatures (the file path's features, causally) → LiveBeatTracker (tempo,
// beats ahead). Holds only the resampler's filter state, LiveFeatures' rolling buffer
// and the tracker's 8 s of onset envelope: no audio history.
import { ANALYSIS_SAMPLE_RATE_HZ } from './constants.ts';
import { AUDIO_LIMITS, sampleRateError } from './errors.ts';
import { LiveBeatTracker, type LiveBeatState } from './live-beats.ts';
import { LiveFeatures } from './live-features.ts';
import { StreamingResampler } from './resample.ts';

export interface LiveAnalysisBatch {
  /** Motion frame (10 fps since listening started) of `motion`'s first row. */
  readonly firstMotionFrame: number;
  /** (rows × 73) final feature rows on the 10 fps grid. */
  readonly motion: Float32Array;
  /** The tracker's state when it changed with these samples. */
  readonly beats: LiveBeatState | null;
  /** Audio time analysed so far (the newest onset frame), seconds since listening started. */
  readonly analysedSeconds: number;
  /** Time this batch took, milliseconds (the bench's CPU share). */
  readonly computeMs: number;
  /** Samples held in the rolling buffer now (22050 Hz). */
  readonly samplesHeld: number;
}

export class LiveAnalysis {
  private readonly resampler: StreamingResampler | null;
  private readonly features = new LiveFeatures();
  private readonly tracker = new LiveBeatTracker();
  private envelopeFrames = 0;

  constructor(readonly sampleRateHz: number) {
    if (!(Number.isInteger(sampleRateHz) && sampleRateHz >= AUDIO_LIMITS.minSampleRateHz && sampleRateHz <= AUDIO_LIMITS.maxSampleRateHz)) {
      throw sampleRateError(sampleRateHz);
    }
    this.resampler = sampleRateHz === ANALYSIS_SAMPLE_RATE_HZ ? null : new StreamingResampler(sampleRateHz, ANALYSIS_SAMPLE_RATE_HZ);
  }

  /** Every beat committed so far (predicted before its moment was heard), seconds. */
  get committedBeatsSeconds(): readonly number[] {
    return this.tracker.committedBeatsSeconds;
  }

  push(samples: Float32Array): LiveAnalysisBatch {
    const t0 = performance.now();
    const mono = this.resampler ? this.resampler.push(samples) : samples;
    const batch = this.features.push(mono);
    const beats = this.tracker.push(batch.onsetMedian, batch.levelDb);
    this.envelopeFrames = batch.firstEnvelopeFrame + batch.onsetMedian.length;
    return {
      firstMotionFrame: batch.firstMotionFrame,
      motion: batch.motion,
      beats,
      analysedSeconds: Math.max(0, this.envelopeFrames - 1) * (512 / ANALYSIS_SAMPLE_RATE_HZ),
      computeMs: performance.now() - t0,
      samplesHeld: this.features.samplesHeld,
    };
  }
}
