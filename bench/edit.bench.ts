// A beat edit on a finished dance (issue 20's goal: the change shows within 300 ms of the
// choice): the edited window and the re-seeded next one regenerate, under Node and in
// the Chromium generation worker (edit message → new frames back in the page's motion).
// Baseline in the same run: generating one window of a fresh dance, the unit of work an
// edit repeats twice.
import path from 'node:path';
import type { ViteDevServer } from 'vite';
import { benchCase } from './harness.ts';
import { analyzeFile } from '../web/audio/analyze-file.ts';
import type { AudioAnalysis } from '../web/audio/analyze.ts';
import { GenerationEngine } from '../web/generation/engine.ts';
import type { DanceEditing as EditableDance } from '../web/generation/warped-dance.ts';
import { ownerWindow, type DanceEdits } from '../web/generation/edits.ts';
import { loadModelSet } from '../web/generation/model-store.ts';
import { folderModelSource } from '../web/generation/node-source.ts';
import { repoRoot, startAppServer } from '../tests/helpers/browser.ts';
import { openHarness, type HarnessSession } from '../tests/browser/generation-harness.ts';

const SONG = path.join(repoRoot, 'public/songs/groove-120.mp3');
const SEED = 5;
/** The beat edited: 12 s, in window 2 of 6, so a run regenerates windows 2 and 3. */
const BEAT_FRAME = 120;

let run = 0;
/**
 * A different draw each run, so no run finds its edit already made. As in the app, the
 * draw was offered first (the alternatives panel: `prepare`, untimed), then chosen (timed).
 */
const offeredDraw = (): number => 1000 + run;
const chosenEdits = (window: number): DanceEdits => [{ window, beatFrame: BEAT_FRAME, choice: { drawSeed: 1000 + run++ }, locked: false }];

interface NodeState {
  readonly engine: GenerationEngine;
  readonly analysis: AudioAnalysis;
  readonly dance: EditableDance;
}

async function nodeDance(): Promise<NodeState> {
  const analysis = await analyzeFile(SONG);
  const engine = await GenerationEngine.create(await loadModelSet(folderModelSource(path.join(repoRoot, 'public/models'))));
  const dance = engine.openDance(analysis, engine.createMotion(analysis), { seed: SEED });
  for await (const _window of dance.generate()) {
    // the whole dance first
  }
  return { engine, analysis, dance };
}

async function nodeFirstWindow(s: NodeState): Promise<number> {
  const motion = s.engine.createMotion(s.analysis);
  for await (const w of s.engine.windows(s.analysis, motion, { seed: SEED })) return w.frameCount;
  return 0;
}

interface BrowserState {
  readonly server: ViteDevServer;
  readonly session: HarnessSession;
}

async function browserDance(): Promise<BrowserState> {
  const analysis = await analyzeFile(SONG);
  const { server, url } = await startAppServer();
  const session = await openHarness(url);
  const song = { motion: Array.from(analysis.motion), beats: Array.from(analysis.beatTimesSeconds), duration: analysis.durationSeconds };
  await session.evaluate(`(async () => {
    const song = ${JSON.stringify(song)};
    window.benchSong = { motion: Float32Array.from(song.motion), beatTimesSeconds: song.beats, durationSeconds: song.duration };
    window.benchGenerator = await window.danceClient.DanceGenerator.create({ cacheName: null });
    window.benchJob = window.benchGenerator.generate(window.benchSong, { seed: ${SEED}, editable: true });
    await window.benchJob.done;
  })()`, null);
  return { server, session };
}

async function browserOffer(s: BrowserState): Promise<void> {
  await s.session.evaluate(`(async () => { await window.benchJob.alternatives(${BEAT_FRAME}, [${offeredDraw()}]); })()`, null);
}

async function browserEdit(s: BrowserState): Promise<number> {
  const edits = JSON.stringify(chosenEdits(ownerWindow(BEAT_FRAME, { windowFrames: 70, seedFrames: 20, hopFrames: 50, maxBeats: 20 })));
  return s.session.evaluate<number, null>(`(async () => (await window.benchJob.edit(${edits})).length)()`, null);
}

async function browserFirstWindow(s: BrowserState): Promise<number> {
  return s.session.evaluate<number, null>(`(async () => {
    const job = window.benchGenerator.generate(window.benchSong, { seed: ${SEED} });
    const first = await job.firstWindow;
    job.cancel();
    return first.frameCount;
  })()`, null);
}

async function closeBrowser(s: BrowserState): Promise<void> {
  const problems = s.session.problems.list;
  await s.session.page.evaluate('window.benchGenerator?.dispose()');
  await s.session.close();
  await s.server.close();
  if (problems.length > 0) throw new Error(`the page reported problems: ${problems.join('; ')}`);
}

export const cases = [
  benchCase({
    name: 'node wasm: one window of a fresh dance',
    unit: 'ms',
    iterations: 7,
    setup: nodeDance,
    run: nodeFirstWindow,
    teardown: (s) => s.engine.dispose(),
  }),
  benchCase({
    name: 'node wasm: beat edit (2 windows regenerated)',
    unit: 'ms',
    iterations: 7,
    baseline: 'node wasm: one window of a fresh dance',
    setup: nodeDance,
    prepare: (s) => s.dance.alternatives(BEAT_FRAME, [offeredDraw()]),
    run: (s) => s.dance.setEdits(chosenEdits(ownerWindow(BEAT_FRAME, s.engine.spec))),
    teardown: (s) => s.engine.dispose(),
  }),
  benchCase({
    name: 'chromium wasm worker: one window of a fresh dance',
    unit: 'ms',
    iterations: 7,
    setup: browserDance,
    run: browserFirstWindow,
    teardown: closeBrowser,
  }),
  benchCase({
    name: 'chromium wasm worker: beat edit, choice to frames in the page',
    unit: 'ms',
    iterations: 7,
    baseline: 'chromium wasm worker: one window of a fresh dance',
    setup: browserDance,
    prepare: browserOffer,
    run: browserEdit,
    teardown: closeBrowser,
  }),
];
