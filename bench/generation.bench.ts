// Generation of a 3-minute song (after analysis): time to the first playable window and
// to the whole dance, under Node (onnxruntime-web WASM), in headless Chromium (the
// generation worker, WASM) and in the Python reference (onnxruntime CPU) on the same
// features in the same run. Goals (2-core machine): first window ≤ 0.5 s, whole ≤ 3 s.
// And the engine's start: the three sessions created from the shipped (slimmed) graphs as the
// engine creates them, against the same with onnxruntime's graph optimizer on.
import { spawn, type ChildProcessWithoutNullStreams } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { createInterface, type Interface } from 'node:readline';
import type { ViteDevServer } from 'vite';
import { benchCase } from './harness.ts';
import { venvPython } from './python-env.ts';
import { longSong, renderSong } from '../scripts/songs/index.ts';
import { analyzeSamples, type AudioAnalysis } from '../web/audio/analyze.ts';
import { writeFeatureFiles } from '../web/audio/analyze-file.ts';
import { GenerationEngine } from '../web/generation/engine.ts';
import { loadModelSet, type LoadedModelSet } from '../web/generation/model-store.ts';
import { sessionOptions } from '../web/generation/onnx.ts';
import { folderModelSource } from '../web/generation/node-source.ts';
import { repoRoot, startAppServer } from '../tests/helpers/browser.ts';
import { openHarness, type HarnessSession } from '../tests/browser/generation-harness.ts';

const SONG_SECONDS = 180;
const modelDir = path.join(repoRoot, 'public/models');

interface Song {
  readonly analysis: AudioAnalysis;
  readonly featureDir: string;
}

let songPromise: Promise<Song> | null = null;
/** The 3-minute demo-style song, analysed once by the real audio module. */
function song(): Promise<Song> {
  songPromise ??= (async () => {
    const rendered = renderSong(longSong(SONG_SECONDS));
    const analysis = await analyzeSamples(rendered.channels, rendered.sampleRateHz);
    const featureDir = mkdtempSync(path.join(tmpdir(), 'bench-generation-'));
    await writeFeatureFiles(analysis, featureDir);
    return { analysis, featureDir };
  })();
  return songPromise;
}

/** The Python reference as a long-lived process: the timing leaves out its start-up. */
class PythonReference {
  private constructor(
    private readonly child: ChildProcessWithoutNullStreams,
    private readonly lines: AsyncIterator<string>,
    private readonly rl: Interface,
  ) {}

  static async start(): Promise<PythonReference> {
    const child = spawn(venvPython(), [path.join(repoRoot, 'bench/reference_generate.py'), '--models', modelDir, '--serve']);
    const rl = createInterface({ input: child.stdout });
    const ref = new PythonReference(child, rl[Symbol.asyncIterator](), rl);
    await ref.read();
    return ref;
  }

  private async read(): Promise<{ windows: number; firstWindowMs: number; totalMs: number }> {
    const next = await this.lines.next();
    if (next.done) throw new Error('Python reference exited; run it by hand to see why: bench/reference_generate.py --serve');
    return JSON.parse(next.value) as { windows: number; firstWindowMs: number; totalMs: number };
  }

  async generate(featureDir: string, maxWindows: number | null): Promise<number> {
    this.child.stdin.write(`${JSON.stringify({ features: featureDir, seed: 1, maxWindows })}\n`);
    return (await this.read()).windows;
  }

  stop(): void {
    this.rl.close();
    this.child.kill();
  }
}

interface BrowserState {
  server: ViteDevServer;
  session: HarnessSession;
}

async function openBrowser(): Promise<BrowserState> {
  const { analysis } = await song();
  const { server, url } = await startAppServer();
  const session = await openHarness(url);
  // Plain-text page code: tsx's helpers do not exist inside the page. A reload (Vite's
  // optimizer) loses the page's state, so every evaluation re-creates what it misses.
  await session.evaluate(`(async () => {
    window.benchGenerator = await window.danceClient.DanceGenerator.create({ cacheName: null });
  })()`, null);
  songForPage = { motion: Array.from(analysis.motion), beats: Array.from(analysis.beatTimesSeconds), duration: analysis.durationSeconds };
  await sendSong({ server, session });
  return { server, session };
}

let songForPage: { motion: number[]; beats: number[]; duration: number } | null = null;

/** Puts the song (2 MB as page code) into the page; done once, and again after a reload. */
async function sendSong(state: BrowserState): Promise<void> {
  if (!songForPage) throw new Error('browser bench: no song');
  await state.session.evaluate(`(async () => {
    const song = ${JSON.stringify(songForPage)};
    window.benchSong = { motion: Float32Array.from(song.motion), beatTimesSeconds: song.beats, durationSeconds: song.duration };
  })()`, null);
}

/** Frames generated, or -1 when a reload took the page's song and generator. */
async function browserGenerate(state: BrowserState, firstOnly: boolean): Promise<number> {
  const code = `(async () => {
    if (!window.benchSong) return -1;
    window.benchGenerator ??= await window.danceClient.DanceGenerator.create({ cacheName: null });
    const job = window.benchGenerator.generate(window.benchSong, { seed: 1 });
    const first = await job.firstWindow;
    if (${firstOnly}) { job.cancel(); return first.frameCount; }
    return (await job.done).frameCount;
  })()`;
  const frames = await state.session.evaluate<number, null>(code, null);
  if (frames >= 0) return frames;
  await sendSong(state);
  return state.session.evaluate<number, null>(code, null);
}

async function closeBrowser(state: BrowserState): Promise<void> {
  const problems = state.session.problems.list;
  await state.session.page.evaluate('window.benchGenerator?.dispose()');
  await state.session.close();
  await state.server.close();
  if (problems.length > 0) throw new Error(`the page reported problems: ${problems.join('; ')}`);
}

async function nodeEngine(): Promise<{ engine: GenerationEngine; analysis: AudioAnalysis }> {
  const { analysis } = await song();
  return { engine: await GenerationEngine.create(await loadModelSet(folderModelSource(modelDir))), analysis };
}

async function nodeGenerate(state: { engine: GenerationEngine; analysis: AudioAnalysis }, firstOnly: boolean): Promise<number> {
  const motion = state.engine.createMotion(state.analysis);
  for await (const w of state.engine.windows(state.analysis, motion, { seed: 1 })) {
    if (firstOnly) return w.frameCount;
  }
  return motion.frameCount;
}

type Ort = typeof import('onnxruntime-web');

/** The shipped set's three graphs and the runtime, its .wasm already compiled (as after the first session). */
async function sessionBench(): Promise<{ ort: Ort; set: LoadedModelSet }> {
  const ort = await import('onnxruntime-web');
  ort.env.wasm.numThreads = 1;
  const set = await loadModelSet(folderModelSource(modelDir));
  await (await ort.InferenceSession.create(set.bytes.traj, sessionOptions('wasm'))).release();
  return { ort, set };
}

/** Creates (and releases) the bps, rps and traj sessions; returns how many. */
async function createSessions(s: { ort: Ort; set: LoadedModelSet }, options: Parameters<Ort['InferenceSession']['create']>[1]): Promise<number> {
  const sessions = [];
  for (const bytes of [s.set.bytes.bps, s.set.bytes.rps, s.set.bytes.traj]) sessions.push(await s.ort.InferenceSession.create(bytes, options));
  await Promise.all(sessions.map((x) => x.release()));
  return sessions.length;
}

const python = async (): Promise<{ ref: PythonReference; dir: string }> => ({ ref: await PythonReference.start(), dir: (await song()).featureDir });

export const cases = [
  benchCase({
    name: "node wasm: 3 sessions created, graph optimizer 'all'",
    unit: 'ms',
    iterations: 7,
    setup: sessionBench,
    run: (s) => createSessions(s, { ...sessionOptions('wasm'), graphOptimizationLevel: 'all' }),
  }),
  benchCase({
    name: 'node wasm: 3 sessions created, as the engine does',
    unit: 'ms',
    iterations: 7,
    baseline: "node wasm: 3 sessions created, graph optimizer 'all'",
    setup: sessionBench,
    run: (s) => createSessions(s, sessionOptions('wasm')),
  }),
  benchCase({
    name: 'python reference (onnxruntime CPU, 1 thread): first window',
    unit: 'ms',
    iterations: 5,
    setup: python,
    run: (s) => s.ref.generate(s.dir, 1),
    teardown: (s) => s.ref.stop(),
  }),
  benchCase({
    name: 'python reference (onnxruntime CPU, 1 thread): 3-min song',
    unit: 'ms',
    iterations: 3,
    setup: python,
    run: (s) => s.ref.generate(s.dir, null),
    teardown: (s) => s.ref.stop(),
  }),
  benchCase({
    name: 'node wasm: first window',
    unit: 'ms',
    iterations: 5,
    baseline: 'python reference (onnxruntime CPU, 1 thread): first window',
    setup: nodeEngine,
    run: (s) => nodeGenerate(s, true),
    teardown: (s) => s.engine.dispose(),
  }),
  benchCase({
    name: 'node wasm: 3-min song',
    unit: 'ms',
    iterations: 3,
    baseline: 'python reference (onnxruntime CPU, 1 thread): 3-min song',
    setup: nodeEngine,
    run: (s) => nodeGenerate(s, false),
    teardown: (s) => s.engine.dispose(),
  }),
  benchCase({
    name: 'chromium wasm worker: first window',
    unit: 'ms',
    iterations: 5,
    baseline: 'python reference (onnxruntime CPU, 1 thread): first window',
    setup: openBrowser,
    run: (s) => browserGenerate(s, true),
    teardown: closeBrowser,
  }),
  benchCase({
    name: 'chromium wasm worker: 3-min song',
    unit: 'ms',
    iterations: 3,
    baseline: 'python reference (onnxruntime CPU, 1 thread): 3-min song',
    setup: openBrowser,
    run: (s) => browserGenerate(s, false),
    teardown: closeBrowser,
  }),
];
