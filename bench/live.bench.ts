// Live mode (Listen) of the built app in headless Chromium, the fake microphone fed a WAV
// of a project song (LIVE_SONG, default groove-120; LIVE_RUNS listens, default 3, each in
// a fresh browser). Figures, each the median over the runs (a run's own figure is the
// median over its beats or frames):
// - music start → dancer moving: the live clock from the music's start (the level the
//   tracker counts as music) to the first frame drawn of the dance made for the music.
// - audio-in → pose on screen for a beat: for each beat of the music (the whole-song
//   beats of the file, moved onto the live clock), the page's time (performance.now)
//   the pose for that beat was drawn, minus the page's time the beat's sample was at the
//   AudioContext's input (its context time, mapped to the page's clock by the frames'
//   currentTime readings: the median of wall − currentTime), plus the input latency the
//   microphone track reports (getSettings().latency; 0 where it reports none). Drawn =
//   the first frame of the live loop whose live clock had reached the beat, taken after
//   its draw calls; the compositor's last step to the screen (≤ 1 vsync) is not seen.
// - BAS (metrics.py's beat alignment, bench/beat-alignment.ts) of the live dance and of
//   the whole-song dance of the same file (Node, same engine and seed) over the same
//   stretch of the song: both ways (music → motion beats, metrics.py's; and motion →
//   music beats). In notes (not times).
// - budgets (issue 19, 2-core machine): live analysis < 25 % of one core (the analysis
//   worker's compute time per second of audio, ms/s: 250 ms/s is 25 %), no long task
//   over 50 ms (count in notes, the longest as a figure), 60 fps (median frame interval;
//   beside it in notes, requestAnimationFrame's rate on the page before Listen, when
//   nothing is drawn: what this browser on this machine gives at all). WebGL's renderer
//   (SwiftShader: software) is in notes, as in the journey bench.
import { loadavg } from 'node:os';
import { mkdtemp, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { benchCase, median, type BenchCase } from './harness.ts';
import { beatAlignScores, type BeatAlignmentScores } from './beat-alignment.ts';
import { renderingFacts, startBuiltApp, type BuiltApp, type RenderingFacts } from './journey-driver.ts';
import { runListen, type LiveRun } from './live-driver.ts';
import { encodeWav, projectSong, renderSong } from '../scripts/songs/index.ts';
import { analyzeFile } from '../web/audio/analyze-file.ts';
import { LiveAnalysis } from '../web/audio/live-analysis.ts';
import { GenerationEngine } from '../web/generation/engine.ts';
import { loadModelSet } from '../web/generation/model-store.ts';
import { folderModelSource } from '../web/generation/node-source.ts';
import { silenceFeatures } from '../web/generation/silence.ts';
import { repoRoot } from '../tests/helpers/browser.ts';
import { beatFMeasure } from '../tests/unit/audio/beat-metrics.ts';

const RUNS = Math.max(1, Number(process.env.LIVE_RUNS ?? 3));
const SONG = process.env.LIVE_SONG?.trim() || 'groove-120';
const SONG_SECONDS = 30;
/** Live clock listened to: under the song's length (the fake microphone loops the file). */
const LISTEN_SECONDS = 26;
const RATE_HZ = 44_100;
const FPS = 10;
/** The seed the page's Listen uses (web/ui/listen-service.ts), for the whole-song dance too. */
const SEED = 1;
/** A git ref to measure beside the working tree, listen for listen, e.g. LIVE_BASELINE=HEAD~1 (it needs this bench's page hooks). */
const BASELINE_REF = process.env.LIVE_BASELINE?.trim() || null;

type Build = 'current' | 'baseline';

interface Reference {
  readonly beatsSeconds: readonly number[];
  /** File time the live analysis counts as the music's start. */
  readonly musicStartSeconds: number;
  /** The whole-song dance: (frames × joints × 3) at 10 fps. */
  readonly positions: Float32Array;
  readonly jointCount: number;
}

interface Fixture {
  readonly apps: Readonly<Record<Build, BuiltApp | null>>;
  readonly wav: string;
  readonly dir: string;
  readonly reference: Reference;
}

let fixturePromise: Promise<Fixture> | null = null;
function fixture(): Promise<Fixture> {
  fixturePromise ??= (async () => {
    const dir = await mkdtemp(path.join(tmpdir(), 'bench-live-'));
    const song = renderSong({ ...projectSong(SONG), durationSeconds: SONG_SECONDS, sampleRateHz: RATE_HZ, channelCount: 1 });
    const wav = path.join(dir, `${SONG}.wav`);
    await writeFile(wav, encodeWav(song.channels, RATE_HZ));
    const reference = await wholeSong(wav, song.channels[0]);
    const current = await startBuiltApp();
    const baseline = BASELINE_REF ? await startBuiltApp(BASELINE_REF) : null;
    return { apps: { current, baseline }, wav, dir, reference };
  })();
  return fixturePromise;
}

/** The file path on the same audio, under Node: its beats, its dance, and the live analysis' music start. */
async function wholeSong(wav: string, samples: Float32Array): Promise<Reference> {
  const live = new LiveAnalysis(RATE_HZ);
  let musicStartSeconds = Number.NaN;
  for (let i = 0; i < samples.length && Number.isNaN(musicStartSeconds); i += 2048) {
    const state = live.push(samples.slice(i, i + 2048)).beats;
    if (state && state.mode !== 'idle') musicStartSeconds = state.musicStartSeconds;
  }
  const [features, models, silence] = await Promise.all([analyzeFile(wav), loadModelSet(folderModelSource(path.join(repoRoot, 'public/models'))), silenceFeatures()]);
  const engine = await GenerationEngine.create(models);
  try {
    const motion = await engine.generate(features, { seed: SEED, silenceFeatures: silence });
    return { beatsSeconds: Array.from(features.beatTimesSeconds), musicStartSeconds, positions: motion.positions.slice(), jointCount: motion.skeleton.parents.length };
  } finally {
    await engine.dispose();
  }
}

/** What one listen measured. */
interface RunFigures {
  readonly musicToDanceSeconds: number;
  readonly beatLatenciesMs: readonly number[];
  readonly live: BeatAlignmentScores;
  readonly offline: BeatAlignmentScores;
  readonly liveBeatF: number;
  readonly analysisMsPerSecond: number;
  readonly longTasks: number;
  readonly longestTaskMs: number;
  /** The 5 longest tasks: when (live clock, s after the music's start) and how long (ms). */
  readonly worstTasks: readonly { readonly afterMusicSeconds: number; readonly ms: number }[];
  readonly frameIntervalMs: number;
  readonly framesPerSecond: number;
  readonly idleFramesPerSecond: number;
  /** Live clock: tracker's first tempo; dance window asked; arrived; on screen (s after the music's start). */
  readonly stages: Readonly<Record<string, number>>;
  readonly readout: Readonly<Record<string, string>>;
  readonly inputLatencyMs: number;
  readonly loadAverage1m: number;
}

function figures(run: LiveRun, ref: Reference): RunFigures {
  const r = run.readout;
  const musicLive = Number(r.musicSince);
  const dancingSince = Number(r.dancingSince);
  if (!Number.isFinite(musicLive) || !Number.isFinite(dancingSince)) throw new Error(`live bench: the dancer never danced to the music (readout ${JSON.stringify(r)})`);
  const shift = musicLive - ref.musicStartSeconds; // live clock = file time + shift
  const last = run.frames[run.frames.length - 1];
  const dancing = run.frames.filter((f) => f.dancing && f.liveSeconds >= dancingSince);
  // The page's clock at the AudioContext's time: wall − currentTime is constant but for the
  // steps currentTime moves in and the wait for a frame; the median is the mapping.
  const wallAtContextZero = median(run.frames.map((f) => f.wallMs - 1000 * f.contextSeconds));
  const contextMinusLive = median(run.frames.map((f) => f.contextSeconds - f.liveSeconds));
  const inputLatencyMs = typeof run.trackSettings.latency === 'number' ? 1000 * run.trackSettings.latency : 0;
  const beatsLive = ref.beatsSeconds.map((b) => b + shift).filter((b) => b > dancingSince && b < last.liveSeconds);
  const beatLatenciesMs = beatsLive.flatMap((b) => {
    const drawn = dancing.find((f) => f.liveSeconds >= b);
    return drawn ? [drawn.wallMs - (wallAtContextZero + 1000 * (b + contextMinusLive)) + inputLatencyMs] : [];
  });
  // BAS over the same stretch of the song: from the first dance frame on screen to the end.
  const J3 = run.jointCount * 3;
  const startLive = Math.ceil(dancingSince * FPS);
  const endLive = Math.min(Math.floor(last.liveSeconds * FPS), run.livePositions.length / J3);
  const startFile = Math.round(startLive - shift * FPS);
  const frames = Math.min(endLive - startLive, ref.positions.length / J3 - startFile);
  if (frames < 30) throw new Error(`live bench: only ${frames} frames of the live dance to score`);
  const musicFile = ref.beatsSeconds.map((b) => Math.round(b * FPS) - startFile);
  const musicLiveFrames = ref.beatsSeconds.map((b) => Math.round((b + shift) * FPS) - startLive);
  const live = beatAlignScores(run.livePositions.subarray(startLive * J3, (startLive + frames) * J3), run.jointCount, musicLiveFrames, FPS);
  const offline = beatAlignScores(ref.positions.subarray(startFile * J3, (startFile + frames) * J3), run.jointCount, musicFile, FPS);
  const liveBeats = (r.beatTimes ?? '').split(' ').map(Number).map((t) => t - shift);
  const window = (ts: readonly number[]): number[] => ts.filter((t) => t >= 8 && t < last.liveSeconds - shift - 0.5);
  const intervals = dancing.slice(1).map((f, i) => f.wallMs - dancing[i].wallMs);
  const span = dancing.length > 1 ? (dancing[dancing.length - 1].wallMs - dancing[0].wallMs) / 1000 : Number.NaN;
  const since = (key: string): number => Number(r[key]) - musicLive;
  return {
    musicToDanceSeconds: dancingSince - musicLive,
    beatLatenciesMs,
    live,
    offline,
    liveBeatF: beatFMeasure(window(liveBeats), window(ref.beatsSeconds)),
    analysisMsPerSecond: Number(r.analysisComputeMs) / Number(r.analysedSeconds),
    longTasks: run.longTasks.length,
    longestTaskMs: Math.max(0, ...run.longTasks.map(([, d]) => d)),
    worstTasks: [...run.longTasks]
      .sort((a, b) => b[1] - a[1])
      .slice(0, 5)
      .map(([start, d]) => ({ afterMusicSeconds: Math.round(((start - wallAtContextZero) / 1000 - contextMinusLive - musicLive) * 100) / 100, ms: Math.round(d) })),
    frameIntervalMs: median(intervals),
    framesPerSecond: (dancing.length - 1) / span,
    idleFramesPerSecond: run.idleFramesPerSecond,
    stages: { danceAsked: since('danceAskedSeconds'), danceReady: since('danceReadySeconds'), onScreen: since('dancingSince') },
    readout: { lateWindows: r.lateWindows ?? '0', windowMs: r.windowMs, leadSeconds: r.leadSeconds, danceLeadSeconds: r.danceLeadSeconds, danceFirstFrame: r.danceFirstFrame, windowTimesMs: r.windowTimesMs, musicSince: r.musicSince, danceAskedSeconds: r.danceAskedSeconds, analysisLagSeconds: r.analysisLagSeconds, tempoBpm: r.tempoBpm },
    inputLatencyMs,
    loadAverage1m: loadavg()[0],
  };
}

let facts: RenderingFacts | null = null;
let runsPromise: Promise<Record<Build, RunFigures[]>> | null = null;
/** The listens, run once for every case; with a baseline, its listens alternate with the working tree's (same load). */
function runs(): Promise<Record<Build, RunFigures[]>> {
  runsPromise ??= (async () => {
    const { apps, wav, reference } = await fixture();
    facts ??= await renderingFacts(apps.current!);
    const out: Record<Build, RunFigures[]> = { current: [], baseline: [] };
    for (let i = 0; i < RUNS; i++) {
      for (const which of ['baseline', 'current'] as const) {
        const app = apps[which];
        if (!app) continue;
        const run = figures(await runListen(app, wav, LISTEN_SECONDS), reference);
        console.log(`  ${app.label} listen ${i + 1}/${RUNS}: dancing ${run.musicToDanceSeconds.toFixed(2)} s after the music (dance window asked ${run.stages.danceAsked.toFixed(2)}, ready ${run.stages.danceReady.toFixed(2)}), beat → screen ${median(run.beatLatenciesMs).toFixed(1)} ms, BAS live ${run.live.bas.toFixed(3)} / whole-song ${run.offline.bas.toFixed(3)}, load ${run.loadAverage1m.toFixed(2)}`);
        out[which].push(run);
      }
    }
    return out;
  })();
  return runsPromise;
}

function figure(name: string, unit: 's' | 'ms', read: (r: RunFigures) => number): BenchCase[] {
  const one = (which: Build, caseName: string, baseline?: string): BenchCase =>
    benchCase({
      name: caseName,
      unit,
      iterations: RUNS,
      warmup: 0,
      reportsMs: true,
      ...(baseline ? { baseline } : {}),
      setup: async () => ({ all: (await runs())[which], next: 0 }),
      run: (state) => {
        const value = read(state.all[state.next++]);
        if (!Number.isFinite(value)) throw new Error(`live bench: "${caseName}" measured ${value}`);
        return Math.max(0, unit === 's' ? 1000 * value : value);
      },
    });
  if (!BASELINE_REF) return [one('current', name)];
  const base = `${name} [${BASELINE_REF}]`;
  return [one('baseline', base), one('current', name, base)];
}

export const cases: BenchCase[] = [
  ...figure('music start → dancer moving (goal ≤ 4 s)', 's', (r) => r.musicToDanceSeconds),
  ...figure('music start → first dance window asked', 's', (r) => r.stages.danceAsked),
  ...figure('music start → first dance window ready', 's', (r) => r.stages.danceReady),
  ...figure('audio-in → pose on screen for a beat', 'ms', (r) => median(r.beatLatenciesMs)),
  ...figure('live analysis per second of audio (goal < 250 ms = 25 % of a core)', 'ms', (r) => r.analysisMsPerSecond),
  ...figure('longest long task while listening (goal: none over 50 ms)', 'ms', (r) => r.longestTaskMs),
  ...figure('frame interval while dancing (goal 16.7 ms = 60 fps)', 'ms', (r) => r.frameIntervalMs),
];

const med = (all: readonly RunFigures[], read: (r: RunFigures) => number): number => Math.round(median(all.map(read)) * 1000) / 1000;

/** Printed and written to results.json beside the machine (run.ts asks for it after the cases). */
export async function notes(): Promise<Record<string, unknown>> {
  const done = runsPromise ? await runsPromise : { current: [], baseline: [] };
  const result = {
    baseline: BASELINE_REF,
    ...(BASELINE_REF ? { baselineRuns: summary(done.baseline) } : {}),
    ...summary(done.current),
    rendering: facts,
  };
  if (fixturePromise) {
    const { apps, dir } = await fixturePromise;
    await Promise.all([apps.current?.close(), apps.baseline?.close(), rm(dir, { recursive: true, force: true })]);
  }
  fixturePromise = null;
  return result;
}

function summary(all: readonly RunFigures[]): Record<string, unknown> {
  return {
    song: `${SONG}, ${SONG_SECONDS} s, ${RATE_HZ} Hz mono WAV through --use-file-for-fake-audio-capture`,
    listenSeconds: LISTEN_SECONDS,
    runs: RUNS,
    medians: all.length
      ? {
          basLive: med(all, (r) => r.live.bas),
          basWholeSong: med(all, (r) => r.offline.bas),
          basLiveMotionToMusic: med(all, (r) => r.live.motionToMusic),
          basWholeSongMotionToMusic: med(all, (r) => r.offline.motionToMusic),
          liveBeatFAfter8s: med(all, (r) => r.liveBeatF),
          longTasksOver50ms: med(all, (r) => r.longTasks),
          framesPerSecond: med(all, (r) => r.framesPerSecond),
          framesPerSecondBeforeListen: med(all, (r) => r.idleFramesPerSecond),
          analysisCoreShare: med(all, (r) => r.analysisMsPerSecond / 1000),
        }
      : null,
    perRun: all.map((r) => ({
      musicToDanceSeconds: r.musicToDanceSeconds,
      stages: r.stages,
      beatLatencyMs: { median: median(r.beatLatenciesMs), min: Math.min(...r.beatLatenciesMs), max: Math.max(...r.beatLatenciesMs), beats: r.beatLatenciesMs.length },
      inputLatencyMs: r.inputLatencyMs,
      live: r.live,
      wholeSong: r.offline,
      liveBeatF: r.liveBeatF,
      longTasks: r.longTasks,
      worstTasks: r.worstTasks,
      framesPerSecond: r.framesPerSecond,
      idleFramesPerSecond: r.idleFramesPerSecond,
      readout: r.readout,
      loadAverage1m: r.loadAverage1m,
    })),
  };
}
