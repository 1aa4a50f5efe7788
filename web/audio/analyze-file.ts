// Node: analyse an audio file on disk (decode + resample streamed, then analyzeMono).
import { writeFile, mkdir } from 'node:fs/promises';
import path from 'node:path';
import { analyzeMono, type AnalyzeOptions, type AudioAnalysis } from './analyze.ts';
import { decodeFileToMono } from './decode-node.ts';
import { abortedError } from './errors.ts';
import { encodeFeatureFiles } from './feature-file.ts';

/** Progress: decoding (with resampling) covers the first DECODE_SHARE, the analysis the rest. */
const DECODE_SHARE = 0.4;

export async function analyzeFile(filePath: string, options: AnalyzeOptions = {}): Promise<AudioAnalysis> {
  const decoded = await decodeFileToMono(filePath, (fraction) =>
    options.onProgress?.({ stage: 'decode', fraction: DECODE_SHARE * Math.min(1, fraction) }),
  );
  if (options.signal?.aborted) throw abortedError();
  return analyzeMono(decoded.samples, decoded.durationSeconds, options, DECODE_SHARE, decoded.warnings);
}

/** Writes features.json, analysis.f32 and motion.f32 into `outDir` (created if missing). */
export async function writeFeatureFiles(result: AudioAnalysis, outDir: string): Promise<void> {
  const { json, analysis, motion } = encodeFeatureFiles(result);
  await mkdir(outDir, { recursive: true });
  await writeFile(path.join(outDir, json.files.analysis), analysis);
  await writeFile(path.join(outDir, json.files.motion), motion);
  // Last, so a features.json present means the matrices beside it are complete.
  await writeFile(path.join(outDir, 'features.json'), `${JSON.stringify(json, null, 1)}\n`);
}
