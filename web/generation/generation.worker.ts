// The generation Web Worker: loads and verifies the model set once, then generates
// dances window by window, posting each window's positions as soon as it exists. All
// network runs happen here, so the page's main thread never runs a long task for them.
/// <reference lib="webworker" />
import { GenerationEngine, type RemoteTrajectory } from './engine.ts';
import { fixtureDifferences, parseFixture } from './fixture.ts';
import { httpModelSource, startModelSet } from './model-store.ts';
import { silenceFeatures } from './silence.ts';
import { LiveDanceSession } from './live-session.ts';
import { MODEL_NAMES } from './spec.ts';
import { mapBeatPoses, type FromTrajectoryWorker, type FromWorker, type ToTrajectoryWorker, type ToWorker } from './protocol.ts';
import type { DanceEditing } from './warped-dance.ts';
import { isEditsError, type DanceEdits } from './edits.ts';
import { nextMacrotask } from '../util/macrotask.ts';
import { markJourney } from '../util/journey-marks.ts';

markJourney('gen:worker-start');

declare const self: DedicatedWorkerGlobalScope;

let engine: Promise<GenerationEngine> | null = null;
let silence: Promise<Float32Array> | null = null;
const jobs = new Map<number, AbortController>();
/** Finished dances kept for editing, by job id, until the page cancels (frees) them. */
const dances = new Map<number, DanceEditing>();
/** Live-mode sessions (one per Listen), by job id. */
const live = new Map<number, Promise<LiveDanceSession>>();
/** Jobs cancelled while still waiting in the queue. */
const cancelledEarly = new Set<number>();
// Network runs of one session must not interleave: jobs and checks run one after another.
let queue: Promise<void> = Promise.resolve();
const enqueue = (task: () => Promise<void>, fail: (error: unknown) => void): void => {
  queue = queue.then(task).catch(fail);
};

/**
 * Lets queued messages (a cancel, a close) run: network runs resolve through microtasks
 * only, so without a macrotask turn between windows a job could not be stopped.
 */
const yieldToMessages = nextMacrotask;

const post = (message: FromWorker, transfer: Transferable[] = []): void => self.postMessage(message, transfer);
const messageOf = (error: unknown): string => (error instanceof Error ? error.message : String(error));

async function open(message: Extract<ToWorker, { type: 'open' }>): Promise<void> {
  const t0 = performance.now();
  silence = silenceFeatures();
  // The runtime starts and each session is created while the other networks still load.
  const load = await startModelSet(httpModelSource(message.modelsUrl, message.modelFiles), { cacheName: message.cacheName });
  for (const name of MODEL_NAMES) void load.bytes[name].then(() => markJourney(`gen:model:${load.spec.models[name].file}`), () => undefined);
  void load.set.then(() => markJourney('gen:models-loaded'), () => undefined);
  engine = GenerationEngine.create(load, { backends: message.backends, allowSoftwareWebGPU: message.allowSoftwareWebGPU });
  const e = await engine;
  const models = await load.set;
  markJourney('gen:opened');
  post({
    type: 'opened',
    backend: e.backend,
    skeleton: e.skeleton,
    fps: e.spec.fps,
    windowFrames: e.spec.windowFrames,
    seedFrames: e.spec.seedFrames,
    seedNames: e.seeds.seeds.map((s) => s.name),
    modelOrigins: models.origins,
    modelVersion: e.spec.version,
    loadMs: performance.now() - t0,
  });
  trajectoryBytes = models.bytes.traj;
}

/**
 * The trajectory network in a worker of its own (traj.worker.ts). The page asks for it
 * ('start-helpers') when it is not processing a song: the worker's script loads and the
 * runtime's .wasm is fetched again (from the browser's cache) then, since a song's
 * processing must make no request; the runtime is compiled and the session made only
 * after a dance's first window (`load`), on the core the generation leaves idle, so that
 * the start takes nothing from a song's decoding and analysis. From when it is ready on,
 * it runs each window's trajectory while this worker runs the next window's poses. Until
 * then, or if it fails, the trajectory runs here as before: the same dance either way. Not
 * used on WebGPU (another backend's numbers) nor where a worker cannot start a worker.
 */
class TrajectoryWorker implements RemoteTrajectory {
  private readonly worker: Worker;
  private wasm: ArrayBuffer | null = null;
  private loading = false;
  private loadOnFetch = false;
  private isReady = false;
  private lost = false;
  private nextId = 1;
  private readonly pending = new Map<number, { resolve(r: { rootDisp: Float32Array; ms: number }): void; reject(e: Error): void }>();

  constructor(private readonly graph: Uint8Array, private readonly dims: readonly number[], wasmUrl: string) {
    this.worker = new Worker(new URL('./traj.worker.ts', import.meta.url), { type: 'module' });
    this.worker.onmessage = (event: MessageEvent<FromTrajectoryWorker>) => {
      const m = event.data;
      if (m.type === 'ready') this.isReady = !this.lost;
      else if (m.type === 'failed') this.lose(m.message);
      else {
        const p = this.pending.get(m.id);
        this.pending.delete(m.id);
        if (m.type === 'result') p?.resolve({ rootDisp: m.rootDisp, ms: m.ms });
        else p?.reject(new Error(m.message));
      }
    };
    this.worker.onerror = (event) => {
      event.preventDefault();
      this.lose(event.message || 'could not start');
    };
    fetch(wasmUrl).then((r) => (r.ok ? r.arrayBuffer() : Promise.reject(new Error(`HTTP ${r.status}`)))).then(
      (wasm) => {
        this.wasm = wasm;
        if (this.loadOnFetch) this.load(IDLE_WARM_UP_RUNS);
      },
      (error: unknown) => this.lose(`the runtime's .wasm could not be fetched (${error instanceof Error ? error.message : String(error)})`),
    );
  }

  get ready(): boolean {
    return this.isReady;
  }

  /** load() on an idle page, as soon as the .wasm is in: warmed up longer. */
  loadWhenFetched(): void {
    this.loadOnFetch = true;
    this.load(IDLE_WARM_UP_RUNS);
  }

  /** Compiles the runtime and opens the session there, once (when the .wasm is in). */
  load(warmUpRuns = 1): void {
    if (this.loading || this.lost || !this.wasm) return;
    this.loading = true;
    const wasm = this.wasm;
    this.wasm = null;
    this.worker.postMessage({ type: 'open', bytes: this.graph, dims: this.dims, wasm, warmUpRuns } satisfies ToTrajectoryWorker, [wasm]);
  }

  run(poses: Float32Array): Promise<{ rootDisp: Float32Array; ms: number }> {
    if (!this.isReady) return Promise.reject(new Error('trajectory worker not ready'));
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage({ type: 'run', id, poses } satisfies ToTrajectoryWorker, [poses.buffer]);
    });
  }

  dispose(): void {
    this.lose('closed');
  }

  private lose(reason: string): void {
    this.lost = true;
    this.isReady = false;
    this.worker.terminate();
    for (const p of this.pending.values()) p.reject(new Error(`trajectory worker: ${reason}`));
    this.pending.clear();
  }
}

/** Trajectory runs on an idle page before the worker says it is ready (16 × 11 ms a run under Node). */
const IDLE_WARM_UP_RUNS = 16;

let trajectoryWorker: TrajectoryWorker | null = null;
/** The verified trajectory graph, once the engine is open. */
let trajectoryBytes: Uint8Array | null = null;

/** The runtime's .wasm as this worker fetched it (resource timing), or null. */
function fetchedWasmUrl(): string | null {
  const entries = typeof performance.getEntriesByType === 'function' ? performance.getEntriesByType('resource') : [];
  return entries.map((e) => e.name).find((name) => /\.wasm(\?|$)/.test(name)) ?? null;
}

/** Starts the trajectory worker where it can run (WASM, workers that start workers); once. */
function startTrajectoryWorker(e: GenerationEngine, bytes: Uint8Array): void {
  if (trajectoryWorker || e.backend.backend !== 'wasm' || typeof Worker === 'undefined') return;
  const wasmUrl = fetchedWasmUrl();
  if (!wasmUrl) return;
  try {
    trajectoryWorker = new TrajectoryWorker(bytes, [1, e.spec.windowFrames, e.spec.boneChildren.length, 3], wasmUrl);
  } catch {
    trajectoryWorker = null;
  }
}

async function generate(message: Extract<ToWorker, { type: 'generate' }>): Promise<void> {
  if (!engine || !silence) throw new Error('generation worker: "generate" before "open"');
  if (cancelledEarly.delete(message.jobId)) return;
  const e = await engine;
  const controller = new AbortController();
  jobs.set(message.jobId, controller);
  markJourney('gen:job-start');
  try {
    const features = { durationSeconds: message.durationSeconds, beatTimesSeconds: message.beatTimesSeconds, motion: message.motion };
    const motion = e.createMotion(features);
    const trajectory = trajectoryWorker ?? undefined;
    const options = { seed: message.seed, seedIndex: message.seedIndex, silenceFeatures: await silence, signal: controller.signal, trajectory };
    const dance = e.openDance(features, motion, options);
    let edits: DanceEdits = [];
    let editsError: string | null = null;
    try {
      edits = message.edits === undefined ? [] : dance.check(message.edits);
    } catch (error) {
      if (!isEditsError(error)) throw error;
      editsError = `The link's beat edits do not fit this song, so the dance is shown without them (${error.message}).`;
    }
    post({ type: 'dance-opened', jobId: message.jobId, editableBeatFrames: Int32Array.from(dance.editableBeatFrames), edits, editsError });
    for await (const w of dance.generate(edits, controller.signal)) {
      const positions = w.positions.slice();
      if (w.index === 0) markJourney('gen:first-window');
      // After the first window: the song's decoding and analysis are over, a core is free.
      if (w.index === 0) trajectoryWorker?.load();
      post({ type: 'window', jobId: message.jobId, index: w.index, windowCount: w.windowCount, startFrame: w.startFrame, frameCount: w.frameCount, positions, timings: w.timings }, [positions.buffer]);
      await yieldToMessages();
    }
    if (message.editable) dances.set(message.jobId, dance);
    markJourney('gen:job-done');
    post({ type: 'done', jobId: message.jobId });
  } finally {
    jobs.delete(message.jobId);
  }
}

function danceOf(jobId: number): DanceEditing {
  const dance = dances.get(jobId);
  if (!dance) throw new Error('This dance is no longer open for editing (a newer one replaced it). Make the edit again.');
  return dance;
}

async function edit(message: Extract<ToWorker, { type: 'edit' }>): Promise<void> {
  const dance = danceOf(message.jobId);
  const J3 = dance.motion.skeleton.parents.length * 3;
  const ranges = (await dance.setEdits(dance.check(message.edits))).map((r) => ({
    startFrame: r.startFrame,
    positions: dance.motion.positions.slice(r.startFrame * J3, (r.startFrame + r.frameCount) * J3),
  }));
  post({ type: 'edited', requestId: message.requestId, ranges }, ranges.map((r) => r.positions.buffer));
}

async function alternatives(message: Extract<ToWorker, { type: 'alternatives' }>): Promise<void> {
  const dance = danceOf(message.jobId);
  const alt = await dance.alternatives(message.beatFrame, message.drawSeeds);
  const e = await engine!;
  const pose = (bones: Float32Array): Float32Array => e.standingPose(bones);
  post({ type: 'alternatives', requestId: message.requestId, ...mapBeatPoses(alt, pose), currentBones: alt.current });
}

async function liveWindow(message: Extract<ToWorker, { type: 'live-window' }>): Promise<void> {
  const session = await live.get(message.jobId);
  if (!session || !silence) return; // closed meanwhile
  const { windowFrames } = session.geometry;
  let audio = message.audio;
  if (!audio) {
    const row = await silence;
    audio = new Float32Array(windowFrames * row.length);
    for (let t = 0; t < windowFrames; t++) audio.set(row, t * row.length);
  }
  const result = await session.window({ firstNewFrame: message.firstNewFrame, audio, beats: Array.from(message.beats) });
  post({ type: 'live-window', jobId: message.jobId, requestId: message.requestId, ...result }, [result.positions.buffer]);
}

async function checkFixture(message: Extract<ToWorker, { type: 'check-fixture' }>): Promise<void> {
  if (!engine) throw new Error('generation worker: "check-fixture" before "open"');
  const e = await engine;
  const response = await fetch(message.url);
  if (!response.ok) throw new Error(`Could not fetch ${message.url}: HTTP ${response.status}`);
  const fixture = parseFixture(await response.json(), 'fixture.json');
  const differences = await fixtureDifferences((name, feeds) => e.runNetwork(name, feeds), fixture);
  post({ type: 'fixture', requestId: message.requestId, differences, tolerance: fixture.tolerance });
}

self.onmessage = (event: MessageEvent<ToWorker>): void => {
  const message = event.data;
  const fail = (error: unknown): void => {
    const ids = message.type === 'generate' || message.type === 'live-window' || message.type === 'live-open' ? { jobId: message.jobId }
      : message.type === 'check-fixture' || message.type === 'edit' || message.type === 'alternatives' ? { requestId: message.requestId } : {};
    post({ type: 'error', ...ids, message: messageOf(error) });
  };
  switch (message.type) {
    case 'open':
      open(message).catch(fail);
      break;
    case 'generate':
      enqueue(() => generate(message), fail);
      break;
    case 'start-helpers':
      void engine?.then((e) => {
        if (trajectoryBytes) startTrajectoryWorker(e, trajectoryBytes);
        if (message.load) trajectoryWorker?.loadWhenFetched();
      }, () => undefined);
      break;
    case 'cancel': {
      const job = jobs.get(message.jobId);
      if (job) job.abort();
      else if (!dances.delete(message.jobId)) cancelledEarly.add(message.jobId);
      break;
    }
    case 'edit':
      enqueue(() => edit(message), fail);
      break;
    case 'alternatives':
      enqueue(() => alternatives(message), fail);
      break;
    case 'live-open':
      if (!engine) {
        fail(new Error('generation worker: "live-open" before "open"'));
        break;
      }
      live.set(message.jobId, engine.then((e) => {
        const bank = e.seeds.seeds.length;
        return new LiveDanceSession(e, message.seed, message.seedIndex ?? (((message.seed % bank) + bank) % bank));
      }));
      break;
    case 'live-window':
      enqueue(() => liveWindow(message), fail);
      break;
    case 'live-close':
      live.delete(message.jobId);
      break;
    case 'check-fixture':
      enqueue(() => checkFixture(message), fail);
      break;
    case 'close':
      for (const job of jobs.values()) job.abort();
      dances.clear();
      // After the running job stops: release the sessions, then say so.
      enqueue(async () => {
        trajectoryWorker?.dispose();
        trajectoryWorker = null;
        await (await engine)?.dispose();
        engine = null;
        post({ type: 'closed' });
      }, fail);
      break;
  }
};
