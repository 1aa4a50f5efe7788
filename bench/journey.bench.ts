// A person's journey through the built app (vite build + vite preview, headless Chromium):
// a cold first visit (fresh browser: empty cache, no service worker), the engine starting,
// a 3-minute 48 kHz mp3 given through the file chooser, then a second song on the same
// page (warm); and a cold visit that gives the song at once, before the engine is ready.
// Every figure is a stage between two journey marks (web/util/journey-marks.ts) of the
// page and its workers, the median over JOURNEY_RUNS visits (default 5).
// Goals (2-core machine, idle): load → engine ready ≤ 3 s; song → Play ≤ 1.5 s; song →
// whole dance ≤ 3 s. See docs/JOURNEY.md for what was measured.
import { loadavg } from 'node:os';
import { benchCase, type BenchCase } from './harness.ts';
import { renderingFacts, runJourney, startBuiltApp, writeSong, type BuiltApp, type JourneyTimeline, type RenderingFacts } from './journey-driver.ts';

const SONG_SECONDS = 180;
const RUNS = Math.max(1, Number(process.env.JOURNEY_RUNS ?? 5));
const DROP_AT_ONCE_RUNS = Math.max(1, Math.ceil(RUNS / 2));
/** Milliseconds a cold visit waits after engine ready before giving the song (a person picking it); default 0. */
const PICK_MS = Math.max(0, Number(process.env.JOURNEY_PICK_MS ?? 0));
/** A git ref to measure beside the working tree, visit for visit, e.g. JOURNEY_BASELINE=HEAD~3. */
const BASELINE_REF = process.env.JOURNEY_BASELINE?.trim() || null;

type Kind = 'cold' | 'drop-at-once';
type Build = 'current' | 'baseline';

interface Fixture {
  readonly apps: Readonly<Record<Build, BuiltApp | null>>;
  readonly song: { file: string; remove(): Promise<void> };
}

let fixturePromise: Promise<Fixture> | null = null;
function fixture(): Promise<Fixture> {
  fixturePromise ??= (async () => {
    const song = await writeSong(SONG_SECONDS);
    const current = await startBuiltApp();
    const baseline = BASELINE_REF ? await startBuiltApp(BASELINE_REF) : null;
    return { apps: { current, baseline }, song };
  })();
  return fixturePromise;
}

let facts: RenderingFacts | null = null;
const loadAverages: number[] = [];
const visits = new Map<Kind, Promise<Record<Build, JourneyTimeline[]>>>();

/**
 * The visits of one kind, run once and shared by every stage case that reads them. With a
 * baseline, its visits alternate with the working tree's, so both see the same load.
 */
function journeys(kind: Kind): Promise<Record<Build, JourneyTimeline[]>> {
  let found = visits.get(kind);
  if (!found) {
    found = (async () => {
      const { apps, song } = await fixture();
      facts ??= await renderingFacts(apps.current!);
      const out: Record<Build, JourneyTimeline[]> = { current: [], baseline: [] };
      const runs = kind === 'cold' ? RUNS : DROP_AT_ONCE_RUNS;
      const options = kind === 'cold' ? { dropAtOnce: false, songs: 2, pickMs: PICK_MS } : { dropAtOnce: true, songs: 1 };
      for (let i = 0; i < runs; i++) {
        for (const which of ['current', 'baseline'] as const) {
          const built = apps[which];
          if (!built) continue;
          loadAverages.push(Math.round(loadavg()[0] * 100) / 100);
          const timeline = await runJourney(built, song.file, options);
          out[which].push(timeline);
          console.log(`  ${kind} visit ${i + 1}/${runs} of ${built.label} (load ${loadAverages.at(-1)}): ${summary(timeline)}`);
        }
      }
      return out;
    })();
    visits.set(kind, found);
  }
  return found;
}

/** The headline figures of one visit, logged as it ends (a run cut short still tells). */
function summary(t: JourneyTimeline): string {
  const s = (ms: number | undefined): string => (ms === undefined || Number.isNaN(ms) ? '–' : `${(ms / 1000).toFixed(2)} s`);
  const mark = (name: string, n = 0): number | undefined => t.marks.get(name)?.[n];
  const since = (a: number | undefined, b: number | undefined): number | undefined => (a === undefined || b === undefined ? undefined : a - b);
  const songs = (t.marks.get('song:given') ?? []).map((_, n) =>
    `song ${n + 1}: Play ${s(since(mark('song:play-shown', n), mark('song:given', n)))}, dance ${s(since(mark('song:complete', n), mark('song:given', n)))}`);
  return [`load ${s(t.loadEventMs)}`, `engine ready ${s(since(mark('engine:ready'), t.loadEventMs))} after load`, ...songs].join(', ');
}

/** A mark's `occurrence`-th time (0-based), ms since navigation; a missing mark says which. */
function at(t: JourneyTimeline, name: string, occurrence = 0): number {
  const times = t.marks.get(name);
  const value = times?.[occurrence];
  if (value === undefined) throw new Error(`journey mark "${name}" (#${occurrence + 1}) was not recorded; marks seen: ${[...t.marks.keys()].join(', ')}`);
  return value;
}

function firstWasmFetchMs(t: JourneyTimeline): number {
  const fetch = t.wasmFetches[0];
  if (!fetch) throw new Error('the generation worker fetched no .wasm file');
  return fetch.endMs - fetch.startMs;
}

/**
 * The stage before `name` in the engine's start-up: from the last of these marked before it.
 * A session waits for its own network (`gen:model:<file>`), not the others, where the build
 * creates each session as its network arrives; an older build waits for all three
 * (`gen:models-loaded`).
 */
function engineStep(t: JourneyTimeline, name: string): number {
  const end = at(t, name);
  const keys = [...t.marks.keys()];
  const perModel = keys.some((k) => k.startsWith('gen:model:'));
  const session = /^gen:session:(.+)$/.exec(name);
  const starts = [
    'gen:worker-start', 'gen:probe-done', 'gen:runtime-loaded',
    ...(perModel ? (session ? [`gen:model:${session[1]}`] : []) : ['gen:models-loaded']),
    ...keys.filter((k) => /^gen:(session|warmup):/.test(k)),
  ];
  const before = starts.map((k) => t.marks.get(k)?.[0]).filter((v): v is number => v !== undefined && v < end);
  return end - Math.max(...before);
}

function stage(kind: Kind, name: string, measure: (t: JourneyTimeline) => number): BenchCase[] {
  const one = (which: Build, caseName: string, baseline?: string): BenchCase =>
    benchCase({
      name: caseName,
      unit: 's',
      iterations: kind === 'cold' ? RUNS : DROP_AT_ONCE_RUNS,
      warmup: 0,
      reportsMs: true,
      ...(baseline ? { baseline } : {}),
      setup: async () => ({ timelines: (await journeys(kind))[which], next: 0 }),
      run: (state) => measure(state.timelines[state.next++]),
    });
  if (!BASELINE_REF) return [one('current', name)];
  const base = `${name} [${BASELINE_REF}]`;
  return [one('baseline', base), one('current', name, base)];
}

const cold = (name: string, measure: (t: JourneyTimeline) => number): BenchCase[] => stage('cold', name, measure);

/** The rows of one song's way to a dance; `n` is the song's number on the page (0-based). */
function songStages(label: string, n: number): BenchCase[] {
  const given = (t: JourneyTimeline): number => at(t, 'song:given', n);
  return [
    ...cold(`${label}: given → decoded`, (t) => at(t, 'song:decoded', n) - given(t)),
    ...cold(`${label}: decoded → analysed`, (t) => at(t, 'song:analysed', n) - at(t, 'song:decoded', n)),
    ...cold(`${label}: analysed → first window`, (t) => at(t, 'song:first-window', n) - at(t, 'song:analysed', n)),
    ...cold(`${label}: first window → Play shown`, (t) => at(t, 'song:play-shown', n) - at(t, 'song:first-window', n)),
    ...cold(`${label}: Play shown → first dance frame`, (t) => at(t, 'song:first-dance-frame', n) - at(t, 'song:play-shown', n)),
    ...cold(`${label}: given → Play shown (goal ≤ 1.5 s)`, (t) => at(t, 'song:play-shown', n) - given(t)),
    ...cold(`${label}: given → whole dance (goal ≤ 3 s)`, (t) => at(t, 'song:complete', n) - given(t)),
  ];
}

export const cases: BenchCase[] = [
  ...cold('cold visit: navigation → load event', (t) => t.loadEventMs),
  ...cold('cold visit: load → engine ready (goal ≤ 3 s)', (t) => at(t, 'engine:ready') - t.loadEventMs),
  ...cold('engine: navigation → workers created', (t) => at(t, 'app:workers-created')),
  ...cold('engine: navigation → first 3D frame', (t) => at(t, 'app:first-frame')),
  ...cold('engine: worker created → its script runs', (t) => at(t, 'gen:worker-start') - at(t, 'app:workers-created')),
  ...cold('engine: spec, seeds, 3 models fetched + verified', (t) => at(t, 'gen:models-loaded') - at(t, 'gen:worker-start')),
  // With sessions created as their networks arrive, the probe follows the spec and seeds' fetch.
  ...cold('engine: spec + seeds, WebGPU probe', (t) => engineStep(t, 'gen:probe-done')),
  ...cold('engine: onnxruntime .wasm fetch', firstWasmFetchMs),
  ...cold('engine: bps session created (incl. runtime start)', (t) => engineStep(t, 'gen:session:bps.onnx')),
  ...cold('engine: bps warm-up', (t) => engineStep(t, 'gen:warmup:bps.onnx')),
  ...cold('engine: rps session created', (t) => engineStep(t, 'gen:session:rps.onnx')),
  ...cold('engine: rps warm-up', (t) => engineStep(t, 'gen:warmup:rps.onnx')),
  ...cold('engine: traj session created', (t) => engineStep(t, 'gen:session:traj.onnx')),
  ...cold('engine: traj warm-up', (t) => engineStep(t, 'gen:warmup:traj.onnx')),
  ...cold('engine: worker opened → engine ready on the page', (t) => at(t, 'engine:ready') - at(t, 'gen:opened')),
  ...songStages('first song', 0),
  ...songStages('second song (warm)', 1),
  ...stage('drop-at-once', 'drop at once: navigation → engine ready', (t) => at(t, 'engine:ready')),
  ...stage('drop-at-once', 'drop at once: load → Play shown', (t) => at(t, 'song:play-shown') - t.loadEventMs),
  ...stage('drop-at-once', 'drop at once: load → whole dance', (t) => at(t, 'song:complete') - t.loadEventMs),
];

/** Printed and written to results.json beside the machine (run.ts asks for it after the cases). */
export async function notes(): Promise<Record<string, unknown>> {
  const result = {
    songSeconds: SONG_SECONDS,
    songFormat: 'mp3 48 kHz stereo 192 kb/s',
    coldRuns: RUNS,
    dropAtOnceRuns: DROP_AT_ONCE_RUNS,
    pickMsBeforeFirstSong: PICK_MS,
    baseline: BASELINE_REF,
    loadAverage1mPerVisit: loadAverages,
    rendering: facts,
  };
  if (fixturePromise) {
    const { apps, song } = await fixturePromise;
    await Promise.all([apps.current?.close(), apps.baseline?.close(), song.remove()]);
  }
  fixturePromise = null;
  return result;
}
