// The generation Web Worker: loads and verifies the model set once, then generates
// dances window by window, posting each window's positions as soon as it exists. All
// network runs happen here, so the page's main thread never runs a long task for them.
/// <reference lib="webworker" />
import { GenerationEngine } from './engine.ts';
import { fixtureDifferences, parseFixture } from './fixture.ts';
import { httpModelSource, startModelSet } from './model-store.ts';
import { silenceFeatures } from './silence.ts';
import { LiveDanceSession } from './live-session.ts';
import { MODEL_NAMES } from './spec.ts';
import { mapBeatPoses, type FromWorker, type ToWorker } from './protocol.ts';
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
    const options = { seed: message.seed, seedIndex: message.seedIndex, silenceFeatures: await silence, signal: controller.signal };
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
        await (await engine)?.dispose();
        engine = null;
        post({ type: 'closed' });
      }, fail);
      break;
  }
};
