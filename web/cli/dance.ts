// npm run dance -- <audio file> --out <file> [--seed N] [--edits FILE] [--format json|bvh] [--models DIR]
// The browser's generation engine under Node: decode + analyse the song (web/audio), run
// the shipped networks with onnxruntime-web's WASM backend, write JSON or BVH. `--edits`
// applies the beat edits the app saved ("Save edits"), so the same edited dance comes out.
import { existsSync } from 'node:fs';
import { readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { analyzeFile } from '../audio/analyze-file.ts';
import { isAudioAnalysisError } from '../audio/errors.ts';
import { isEditsError, parseEditsFile } from '../generation/edits.ts';
import { GenerationEngine } from '../generation/engine.ts';
import { loadModelSet } from '../generation/model-store.ts';
import { folderModelSource } from '../generation/node-source.ts';
import { silenceFeatures } from '../generation/silence.ts';
import { SpecError } from '../generation/spec.ts';
import { writeBvh } from '../motion/bvh.ts';
import { writeDanceJson } from '../motion/export-json.ts';

const USAGE = 'usage: npm run dance -- <audio file> --out <file> [--seed N] [--edits FILE] [--format json|bvh] [--models DIR]';
const DEFAULT_MODELS = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../public/models');

export interface DanceArgs {
  readonly audio: string;
  readonly out: string;
  readonly seed: number;
  readonly format: 'json' | 'bvh';
  readonly models: string;
  /** The app's saved edits file, or null. */
  readonly edits: string | null;
}

/** Parses the command line; throws an Error whose message says what is wrong and the usage. */
export function parseDanceArgs(argv: readonly string[]): DanceArgs {
  const positional: string[] = [];
  const flags: Record<string, string> = {};
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a.startsWith('--')) {
      const [key, inline] = a.slice(2).split('=', 2);
      if (!['out', 'seed', 'format', 'models', 'edits'].includes(key)) throw new Error(`unknown option --${key}\n${USAGE}`);
      const value = inline ?? argv[++i];
      if (value === undefined) throw new Error(`--${key} needs a value\n${USAGE}`);
      flags[key] = value;
    } else positional.push(a);
  }
  if (positional.length !== 1) throw new Error(`give exactly one audio file (got ${positional.length})\n${USAGE}`);
  if (!flags.out) throw new Error(`--out <file> is required\n${USAGE}`);
  const seed = flags.seed === undefined ? 0 : Number(flags.seed);
  if (!Number.isInteger(seed) || seed < 0 || seed > 0xffffffff) throw new Error(`--seed must be an integer in 0..4294967295, got "${flags.seed}"`);
  const format = flags.format ?? (flags.out.toLowerCase().endsWith('.bvh') ? 'bvh' : 'json');
  if (format !== 'json' && format !== 'bvh') throw new Error(`unsupported --format "${format}". Should be one of: json, bvh`);
  return { audio: positional[0], out: flags.out, seed, format, models: flags.models ?? DEFAULT_MODELS, edits: flags.edits ?? null };
}

/** Reads the app's edits file; its seed must be the one asked for (edits belong to a dance). */
async function readEdits(file: string, seed: number): Promise<{ frameCount: number; edits: unknown }> {
  if (!existsSync(file)) throw new Error(`edits file "${file}" does not exist. Save it from the app with "Save edits".`);
  const parsed = parseEditsFile(await readFile(file, 'utf8'), file);
  if (parsed.seed !== seed) throw new Error(`${file} holds edits of the dance with seed ${parsed.seed}; run with --seed ${parsed.seed}`);
  return parsed;
}

async function main(argv: string[]): Promise<number> {
  let args: DanceArgs;
  try {
    args = parseDanceArgs(argv);
  } catch (error) {
    process.stderr.write(`error: ${(error as Error).message}\n`);
    return 2;
  }
  const log = (line: string): boolean => process.stderr.write(`${line}\n`);
  if (!existsSync(args.audio)) {
    process.stderr.write(`error: audio file "${args.audio}" does not exist. Give the path of an mp3, wav, ogg or flac file.\n`);
    return 1;
  }
  try {
    const editsFile = args.edits === null ? null : await readEdits(args.edits, args.seed);
    const t0 = performance.now();
    const [features, models, silence] = await Promise.all([
      analyzeFile(args.audio),
      loadModelSet(folderModelSource(args.models)),
      silenceFeatures(),
    ]);
    const t1 = performance.now();
    const engine = await GenerationEngine.create(models);
    try {
      const why = engine.backend.fallbacks.map((f) => `${f.backend}: ${f.reason}`).join('; ');
      log(`analysed ${features.durationSeconds.toFixed(1)} s, ${features.beatTimesSeconds.length} beats, ${features.tempoBpm.toFixed(1)} BPM in ${((t1 - t0) / 1000).toFixed(2)} s`);
      log(`backend ${engine.backend.backend}${why ? ` (not used: ${why})` : ''}`);
      const t2 = performance.now();
      const motion = engine.createMotion(features);
      if (editsFile && editsFile.frameCount !== motion.positions.length / (motion.skeleton.parents.length * 3)) {
        throw new Error(`${args.edits} was made on a song of ${editsFile.frameCount} frames (${(editsFile.frameCount / 10).toFixed(1)} s); ${args.audio} has ${features.durationSeconds.toFixed(1)} s. Give the song the edits were made on.`);
      }
      let firstMs = 0;
      let windows = 0;
      const edits = editsFile?.edits ?? [];
      for await (const w of engine.windows(features, motion, { seed: args.seed, silenceFeatures: silence, edits })) {
        if (w.index === 0) firstMs = performance.now() - t2;
        windows = w.windowCount;
      }
      const totalMs = performance.now() - t2;
      log(`generated ${motion.frameCount} frames in ${windows} windows: first window ${firstMs.toFixed(0)} ms, all ${totalMs.toFixed(0)} ms`);
      await writeFile(args.out, args.format === 'bvh' ? writeBvh(motion) : writeDanceJson(motion));
      if (editsFile) log(`applied ${(editsFile.edits as unknown[]).length} beat edits from ${args.edits}`);
      log(`wrote ${args.format.toUpperCase()} to ${args.out}`);
    } finally {
      await engine.dispose();
    }
    return 0;
  } catch (error) {
    if (isEditsError(error)) {
      process.stderr.write(`error: ${error.message}\n`);
      return 1;
    }
    if (isAudioAnalysisError(error)) {
      process.stderr.write(`error: ${error.userMessage}\n`);
      return 1;
    }
    if (error instanceof SpecError || error instanceof Error) {
      process.stderr.write(`error: ${error.message}\n`);
      return 1;
    }
    throw error;
  }
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  process.exitCode = await main(process.argv.slice(2));
}
