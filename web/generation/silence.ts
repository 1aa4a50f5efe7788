// The feature row of silence, to pad the song's last window: what the audio analysis
// itself gives for digital silence (its MFCCs are log-floor values, not zeros), so the
// padded frames look to the networks like the quiet they stand for.
import { analyzeSamples } from '../audio/analyze.ts';
import { ANALYSIS_SAMPLE_RATE_HZ, FEATURE_DIM } from '../audio/constants.ts';

let cached: Promise<Float32Array> | null = null;

/** (73,) features of the middle frame of 3 s of zeros; computed once per process. */
export function silenceFeatures(): Promise<Float32Array> {
  cached ??= analyzeSamples(new Float32Array(3 * ANALYSIS_SAMPLE_RATE_HZ), ANALYSIS_SAMPLE_RATE_HZ).then((a) => {
    const mid = Math.floor(a.motionFrames / 2);
    return a.motion.slice(mid * FEATURE_DIM, (mid + 1) * FEATURE_DIM);
  });
  return cached;
}
