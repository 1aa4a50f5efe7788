// The analysis grid and the feature layout: the contract of docs/ARCHITECTURE.md.

export const ANALYSIS_SAMPLE_RATE_HZ = 22050;
export const FRAME_SIZE = 2048;
export const HOP = 512;
/** Spectrum bins of one frame, 0 Hz to Nyquist inclusive. */
export const SPECTRUM_BINS = FRAME_SIZE / 2 + 1;
export const MOTION_FPS = 10;

export const MFCC_COEFFICIENTS = 20;
/** meyda's mel filters feeding the MFCC (meyda's default is 26; 40 resolves the low end better). */
export const MFCC_MEL_BANDS = 40;
export const CHROMA_BINS = 12;
/** librosa.onset.onset_strength's log-mel spectrogram. */
export const ONSET_MEL_BANDS = 128;

export interface FeatureBlock {
  name: 'mfcc' | 'mfcc_delta' | 'mfcc_delta2' | 'chroma_cens' | 'onset_strength';
  offset: number;
  size: number;
}

export const FEATURE_LAYOUT: readonly Readonly<FeatureBlock>[] = Object.freeze([
  Object.freeze({ name: 'mfcc', offset: 0, size: 20 } as const),
  Object.freeze({ name: 'mfcc_delta', offset: 20, size: 20 } as const),
  Object.freeze({ name: 'mfcc_delta2', offset: 40, size: 20 } as const),
  Object.freeze({ name: 'chroma_cens', offset: 60, size: 12 } as const),
  Object.freeze({ name: 'onset_strength', offset: 72, size: 1 } as const),
]);

/** Feature dimensions per frame, the same at both rates. */
export const FEATURE_DIM = 73;

/** Time of analysis frame i's centre, seconds. */
export function analysisFrameTimeSeconds(frame: number): number {
  return (frame * HOP) / ANALYSIS_SAMPLE_RATE_HZ;
}

/** Analysis frames of a signal of `sampleCount` samples at 22050 Hz (centred framing). */
export function analysisFrameCount(sampleCount: number): number {
  return 1 + Math.floor(sampleCount / HOP);
}
