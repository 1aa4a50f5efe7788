// The app's facade for generation: one worker per generator, a growing DanceMotion per
// song. Typical use:
//
//   const generator = await DanceGenerator.create({ modelsUrl: '/models/' });
//   const job = generator.generate(analysis, { seed: 3 });
//   await job.firstWindow;   // playable: job.motion.frameCount > 0, grows as windows land
//   await job.done;          // job.motion.complete === true
//   await generator.dispose();
import type { DanceMotion, SkeletonDefinition } from '../motion/types.ts';
import type { BackendName, BackendReport } from './onnx.ts';
import type { SongFeatures, WindowTimings } from './engine.ts';
import type { AlternativesInfo, DanceOpenedInfo, FromWorker, OpenedInfo, ToWorker } from './protocol.ts';
import type { DanceEdits } from './edits.ts';
import type { ModelFileUrls, ModelOrigin } from './model-store.ts';
import type { LiveWindowResult } from './live-session.ts';

/** A live-mode dance in the worker (DanceGenerator.openLive). */
export interface LiveDance {
  /** One window; `audio` null means silence (the idle sway). Rejects with AbortError once closed. */
  window(request: { firstNewFrame: number; audio: Float32Array | null; beats: readonly number[] }): Promise<LiveWindowResult>;
  close(): void;
}

export interface DanceGeneratorOptions {
  /** Folder with spec.json, seeds.json and the networks; default the app's '/models/'. */
  readonly modelsUrl?: string;
  /** Per-file URLs (file name → URL) where the set is not one folder: the npm package's. */
  readonly modelFiles?: ModelFileUrls;
  /** Backends in order of preference; default WebGPU, then WASM. */
  readonly backends?: readonly BackendName[];
  /** Cache Storage bucket for the networks; null disables caching. */
  readonly cacheName?: string | null;
  /** Accept a software WebGPU adapter (SwiftShader); default false (WASM is faster). */
  readonly allowSoftwareWebGPU?: boolean;
}

export interface DanceJobOptions {
  /** Noise seed: same song + same seed = same dance. Default 0. */
  readonly seed?: number;
  /** Seed-bank pose for the first window; default seed modulo the bank size. */
  readonly seedIndex?: number;
  /** Called after each window's frames are in `motion`. */
  readonly onWindow?: (window: WindowInfo, motion: DanceMotion) => void;
  /** Beat edits to generate with (a link's: checked by the worker, see `DanceJob.opened`). */
  readonly edits?: unknown;
  /** Keep the dance in the worker once done, for `edit` and `alternatives`; `cancel` frees it. */
  readonly editable?: boolean;
}

export interface WindowInfo {
  readonly index: number;
  readonly windowCount: number;
  readonly startFrame: number;
  readonly frameCount: number;
  readonly timings: WindowTimings;
}

export interface DanceJob {
  /** Fills in as windows arrive; `frameCount` grows, `complete` turns true at the end. */
  readonly motion: DanceMotion;
  /** Resolves when the first window is in `motion` (playback can start). */
  readonly firstWindow: Promise<DanceMotion>;
  /** Resolves when the whole dance is in `motion`. */
  readonly done: Promise<DanceMotion>;
  /** The dance's editable beats and the edits applied; resolves before `firstWindow`. */
  readonly opened: Promise<DanceOpenedInfo>;
  /**
   * Stops generating (`done` and `firstWindow`, if pending, reject with an AbortError),
   * or frees a finished editable dance.
   */
  cancel(): void;
  /** Applies a whole edit list to the finished dance; the rewritten frames land in `motion`. */
  edit(edits: DanceEdits): Promise<readonly { startFrame: number; frameCount: number }[]>;
  /** The current pose at a beat and the alternatives offered (joint positions). */
  alternatives(beatFrame: number, drawSeeds: readonly number[]): Promise<AlternativesInfo>;
}

interface PendingJob {
  readonly motion: DanceMotion;
  readonly options: DanceJobOptions;
  readonly resolveOpened: (info: DanceOpenedInfo) => void;
  readonly resolveFirst: (m: DanceMotion) => void;
  readonly resolveDone: (m: DanceMotion) => void;
  readonly reject: (e: Error) => void;
}

function deferred<T>(): { promise: Promise<T>; resolve: (v: T) => void; reject: (e: Error) => void } {
  let resolve!: (v: T) => void;
  let reject!: (e: Error) => void;
  const promise = new Promise<T>((res, rej) => {
    resolve = res;
    reject = rej;
  });
  // The caller may only await one of the two job promises: never an unhandled rejection.
  promise.catch(() => undefined);
  return { promise, resolve, reject };
}

export class DanceGenerator {
  private readonly jobs = new Map<number, PendingJob>();
  private readonly requests = new Map<number, { resolve: (m: FromWorker) => void; reject: (e: Error) => void }>();
  private readonly live = new Map<number, Map<number, { resolve: (r: LiveWindowResult) => void; reject: (e: Error) => void }>>();
  private nextId = 1;
  private disposed = false;

  private constructor(
    private readonly worker: Worker,
    /** What the worker opened: backend, skeleton, fps, seed names, model origins, load time. */
    readonly info: OpenedInfo,
  ) {
    worker.onmessage = (event: MessageEvent<FromWorker>) => this.receive(event.data);
    worker.onerror = (event) => this.failAll(new Error(`generation worker crashed: ${event.message}`));
  }

  /** Which backend runs the networks, and why each one before it was not used. */
  get backend(): BackendReport {
    return this.info.backend;
  }

  get skeleton(): SkeletonDefinition {
    return this.info.skeleton;
  }

  /** Where each network's bytes came from this time ('cache' on a later visit). */
  get modelOrigins(): Readonly<Record<string, ModelOrigin>> {
    return this.info.modelOrigins;
  }

  /** Starts the worker, loads (or reads from cache) and verifies the models, opens a backend. */
  static async create(options: DanceGeneratorOptions = {}): Promise<DanceGenerator> {
    const worker = new Worker(new URL('./generation.worker.ts', import.meta.url), { type: 'module', name: 'dance-generation' });
    const modelsUrl = new URL(options.modelsUrl ?? '/models/', location.href).href;
    try {
      const info = await new Promise<OpenedInfo>((resolve, reject) => {
        worker.onmessage = (event: MessageEvent<FromWorker>) => {
          const m = event.data;
          if (m.type === 'opened') resolve(m);
          else if (m.type === 'error') reject(new Error(m.message));
        };
        worker.onerror = (event) => reject(new Error(`generation worker failed to start: ${event.message || 'script error'}`));
        const open: ToWorker = { type: 'open', modelsUrl, modelFiles: options.modelFiles, backends: options.backends, allowSoftwareWebGPU: options.allowSoftwareWebGPU, cacheName: options.cacheName };
        worker.postMessage(open);
      });
      return new DanceGenerator(worker, info);
    } catch (error) {
      worker.terminate();
      throw error;
    }
  }

  /** Generates a dance for analysed song features (web/audio `analyzeSamples` output). */
  generate(features: SongFeatures, options: DanceJobOptions = {}): DanceJob {
    if (this.disposed) throw new Error('DanceGenerator: already disposed');
    const jobId = this.nextId++;
    const frames = features.motion.length / 73;
    if (!Number.isInteger(frames)) throw new Error(`Song features: motion has ${features.motion.length} values, not a multiple of 73 per frame`);
    const motion: DanceMotion = {
      skeleton: this.skeleton,
      fps: this.info.fps,
      positions: new Float32Array(frames * this.skeleton.parents.length * 3),
      frameCount: 0,
      complete: false,
      beatTimesSeconds: Float32Array.from(features.beatTimesSeconds),
      durationSeconds: features.durationSeconds,
      floorY: 0, // the engine grounds every frame
    };
    const first = deferred<DanceMotion>();
    const done = deferred<DanceMotion>();
    const opened = deferred<DanceOpenedInfo>();
    this.jobs.set(jobId, {
      motion,
      options,
      resolveOpened: opened.resolve,
      resolveFirst: first.resolve,
      resolveDone: done.resolve,
      reject: (e) => {
        opened.reject(e);
        first.reject(e);
        done.reject(e);
      },
    });
    // Copies: the caller keeps its features; the worker gets buffers it owns.
    const message: ToWorker = {
      type: 'generate',
      jobId,
      durationSeconds: features.durationSeconds,
      beatTimesSeconds: Float64Array.from(features.beatTimesSeconds),
      motion: features.motion.slice(),
      seed: options.seed ?? 0,
      seedIndex: options.seedIndex,
      edits: options.edits,
      editable: options.editable,
    };
    this.worker.postMessage(message, [message.motion.buffer, message.beatTimesSeconds.buffer]);
    let freed = false;
    return {
      motion,
      firstWindow: first.promise,
      done: done.promise,
      opened: opened.promise,
      cancel: () => {
        if (freed || this.disposed) return;
        freed = true;
        const job = this.jobs.get(jobId);
        if (job) this.jobs.delete(jobId);
        // A running job stops; a finished editable dance is freed in the worker.
        if (job || options.editable) this.worker.postMessage({ type: 'cancel', jobId } satisfies ToWorker);
        job?.reject(new DOMException('Dance generation cancelled', 'AbortError'));
      },
      edit: async (edits) => {
        const m = await this.request<'edited'>((requestId) => ({ type: 'edit', jobId, requestId, edits }));
        const J3 = this.skeleton.parents.length * 3;
        return m.ranges.map((r) => {
          motion.positions.set(r.positions, r.startFrame * J3);
          return { startFrame: r.startFrame, frameCount: r.positions.length / J3 };
        });
      },
      alternatives: (beatFrame, drawSeeds) => this.request<'alternatives'>((requestId) => ({ type: 'alternatives', jobId, requestId, beatFrame, drawSeeds })),
    };
  }

  /**
   * Opens a live-mode dance (web/generation/live-session.ts in the worker): windows are
   * asked for one at a time with `window`, each seeded by the one before.
   */
  openLive(options: { seed?: number; seedIndex?: number } = {}): LiveDance {
    if (this.disposed) throw new Error('DanceGenerator: already disposed');
    const jobId = this.nextId++;
    this.worker.postMessage({ type: 'live-open', jobId, seed: options.seed ?? 0, seedIndex: options.seedIndex } satisfies ToWorker);
    const waiting = new Map<number, { resolve: (r: LiveWindowResult) => void; reject: (e: Error) => void }>();
    this.live.set(jobId, waiting);
    return {
      window: (request) => {
        const requestId = this.nextId++;
        const audio = request.audio ? request.audio.slice() : null;
        const beats = Int32Array.from(request.beats);
        return new Promise<LiveWindowResult>((resolve, reject) => {
          if (!this.live.has(jobId)) return reject(new DOMException('Live dance closed', 'AbortError'));
          waiting.set(requestId, { resolve, reject });
          const message: ToWorker = { type: 'live-window', jobId, requestId, firstNewFrame: request.firstNewFrame, audio, beats };
          this.worker.postMessage(message, audio ? [audio.buffer, beats.buffer] : [beats.buffer]);
        });
      },
      close: () => {
        if (!this.live.delete(jobId)) return;
        for (const w of waiting.values()) w.reject(new DOMException('Live dance closed', 'AbortError'));
        waiting.clear();
        if (!this.disposed) this.worker.postMessage({ type: 'live-close', jobId } satisfies ToWorker);
      },
    };
  }

  private request<T extends FromWorker['type']>(message: (requestId: number) => ToWorker): Promise<Extract<FromWorker, { type: T }>> {
    if (this.disposed) return Promise.reject(new Error('DanceGenerator: already disposed'));
    const requestId = this.nextId++;
    return new Promise((resolve, reject) => {
      this.requests.set(requestId, { resolve: (m) => resolve(m as Extract<FromWorker, { type: T }>), reject });
      this.worker.postMessage(message(requestId));
    });
  }

  /** Runs each network on the export's fixture; largest |difference| per output. */
  async checkFixture(url = new URL('fixture.json', new URL('/models/', location.href)).href): Promise<Record<string, number>> {
    return (await this.request<'fixture'>((requestId) => ({ type: 'check-fixture', requestId, url }))).differences;
  }

  private receive(m: FromWorker): void {
    if (m.type === 'window') {
      const job = this.jobs.get(m.jobId);
      if (!job) return;
      const J3 = this.skeleton.parents.length * 3;
      job.motion.positions.set(m.positions, m.startFrame * J3);
      job.motion.frameCount = m.startFrame + m.frameCount;
      job.motion.complete = m.index === m.windowCount - 1;
      // With edits, the first message may carry several windows at once.
      job.resolveFirst(job.motion);
      job.options.onWindow?.(m, job.motion);
    } else if (m.type === 'live-window') {
      const waiting = this.live.get(m.jobId);
      const pending = waiting?.get(m.requestId);
      waiting?.delete(m.requestId);
      pending?.resolve({ startFrame: m.startFrame, frameCount: m.frameCount, positions: m.positions, timings: m.timings });
    } else if (m.type === 'done') {
      const job = this.jobs.get(m.jobId);
      this.jobs.delete(m.jobId);
      if (job) {
        job.resolveFirst(job.motion);
        job.resolveDone(job.motion);
      }
    } else if (m.type === 'dance-opened') {
      this.jobs.get(m.jobId)?.resolveOpened(m);
    } else if (m.type === 'fixture' || m.type === 'edited' || m.type === 'alternatives') {
      this.requests.get(m.requestId)?.resolve(m);
      this.requests.delete(m.requestId);
    } else if (m.type === 'error') {
      const error = new Error(m.message);
      if (m.jobId !== undefined && this.live.has(m.jobId)) {
        const waiting = this.live.get(m.jobId);
        for (const w of waiting?.values() ?? []) w.reject(error);
        waiting?.clear();
      } else if (m.jobId !== undefined) {
        this.jobs.get(m.jobId)?.reject(error);
        this.jobs.delete(m.jobId);
      } else if (m.requestId !== undefined) {
        this.requests.get(m.requestId)?.reject(error);
        this.requests.delete(m.requestId);
      } else this.failAll(error);
    }
  }

  private failAll(error: Error): void {
    for (const job of this.jobs.values()) job.reject(error);
    for (const request of this.requests.values()) request.reject(error);
    for (const waiting of this.live.values()) for (const w of waiting.values()) w.reject(error);
    this.live.clear();
    this.jobs.clear();
    this.requests.clear();
  }

  /**
   * Starts the trajectory network's own worker (on WASM), so that later dances run each
   * window's trajectory there while the next window's poses run here: a 3-minute song's
   * windows in about two thirds of the time, the same dance. It loads the runtime again
   * (a fetch and a compile), so call it when no song is being processed: the fetch happens
   * then, the compile after the next dance's first window, or at once with `load` (for a
   * page that is idle). Idempotent.
   */
  startHelpers(options: { load?: boolean } = {}): void {
    if (!this.disposed) this.worker.postMessage({ type: 'start-helpers', load: options.load ?? false } satisfies ToWorker);
  }

  /**
   * Cancels every job, releases the worker's ONNX sessions, then ends the worker. If the
   * worker does not answer within `timeoutMs` it is terminated anyway.
   */
  async dispose(timeoutMs = 2000): Promise<void> {
    if (this.disposed) return;
    this.disposed = true;
    this.failAll(new DOMException('DanceGenerator disposed', 'AbortError') as Error);
    await new Promise<void>((resolve) => {
      const timer = setTimeout(resolve, timeoutMs);
      this.worker.onmessage = (event: MessageEvent<FromWorker>) => {
        if (event.data.type === 'closed' || event.data.type === 'error') {
          clearTimeout(timer);
          resolve();
        }
      };
      this.worker.postMessage({ type: 'close' } satisfies ToWorker);
    });
    this.worker.terminate();
  }
}
