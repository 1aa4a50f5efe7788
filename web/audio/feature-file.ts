// The feature files of docs/ARCHITECTURE.md ("Feature file"): features.json plus two
// little-endian float32 matrices. Pure: returns bytes, the caller writes them.
import { ANALYSIS_SAMPLE_RATE_HZ, FEATURE_DIM, FRAME_SIZE, HOP, MOTION_FPS } from './constants.ts';
import type { AudioAnalysis, TempoSegmentSeconds } from './analyze.ts';

export const FEATURE_FILE_VERSION = 1;

export interface FeatureFileJson {
  version: number;
  sampleRateHz: number;
  hop: number;
  frameSize: number;
  durationSeconds: number;
  tempoBpm: number;
  beatTimesSeconds: number[];
  analysisFrames: number;
  motionFrames: number;
  motionFps: number;
  layout: { name: string; offset: number; size: number }[];
  files: { analysis: string; motion: string };
  /** Beyond the contract's minimum: the tempo step function and the analysis beat frames. */
  tempoSegments: TempoSegmentSeconds[];
  beatFrames: number[];
  warnings: string[];
}

function littleEndianBytes(values: Float32Array): Uint8Array {
  const bytes = new Uint8Array(values.length * 4);
  const view = new DataView(bytes.buffer);
  for (let i = 0; i < values.length; i++) view.setFloat32(i * 4, values[i], true);
  return bytes;
}

export function encodeFeatureFiles(result: AudioAnalysis): { json: FeatureFileJson; analysis: Uint8Array; motion: Uint8Array } {
  const json: FeatureFileJson = {
    version: FEATURE_FILE_VERSION,
    sampleRateHz: ANALYSIS_SAMPLE_RATE_HZ,
    hop: HOP,
    frameSize: FRAME_SIZE,
    durationSeconds: result.durationSeconds,
    tempoBpm: result.tempoBpm,
    beatTimesSeconds: Array.from(result.beatTimesSeconds),
    analysisFrames: result.analysisFrames,
    motionFrames: result.motionFrames,
    motionFps: MOTION_FPS,
    layout: result.layout.map((b) => ({ name: b.name, offset: b.offset, size: b.size })),
    files: { analysis: 'analysis.f32', motion: 'motion.f32' },
    tempoSegments: result.tempoSegments,
    beatFrames: Array.from(result.beatFrames),
    warnings: result.warnings,
  };
  if (result.analysis.length !== result.analysisFrames * FEATURE_DIM || result.motion.length !== result.motionFrames * FEATURE_DIM) {
    throw new Error('feature matrices do not match their frame counts');
  }
  return { json, analysis: littleEndianBytes(result.analysis), motion: littleEndianBytes(result.motion) };
}
