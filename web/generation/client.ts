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
import type { FromWorker, OpenedInfo, ToWorker } from './protocol.ts';
import type { ModelFileUrls, ModelOrigin } from './model-store.ts';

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
  /** Stops generating; `done` and `firstWindow` (if pending) reject with an AbortError. */
  cancel(): void;
}

interface PendingJob {
  readonly motion: DanceMotion;
  readonly options: DanceJobOptions;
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
  private readonly requests = new Map<number, { resolve: (v: Record<string, number>) => void; reject: (e: Error) => void }>();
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
    this.jobs.set(jobId, {
      motion,
      options,
      resolveFirst: first.resolve,
      resolveDone: done.resolve,
      reject: (e) => {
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
    };
    this.worker.postMessage(message, [message.motion.buffer, message.beatTimesSeconds.buffer]);
    return {
      motion,
      firstWindow: first.promise,
      done: done.promise,
      cancel: () => {
        const job = this.jobs.get(jobId);
        if (!job) return;
        this.jobs.delete(jobId);
        this.worker.postMessage({ type: 'cancel', jobId } satisfies ToWorker);
        job.reject(new DOMException('Dance generation cancelled', 'AbortError'));
      },
    };
  }

  /** Runs each network on the export's fixture; largest |difference| per output. */
  checkFixture(url = new URL('fixture.json', new URL('/models/', location.href)).href): Promise<Record<string, number>> {
    const requestId = this.nextId++;
    return new Promise((resolve, reject) => {
      this.requests.set(requestId, { resolve, reject });
      this.worker.postMessage({ type: 'check-fixture', requestId, url } satisfies ToWorker);
    });
  }

  private receive(m: FromWorker): void {
    if (m.type === 'window') {
      const job = this.jobs.get(m.jobId);
      if (!job) return;
      const J3 = this.skeleton.parents.length * 3;
      job.motion.positions.set(m.positions, m.startFrame * J3);
      job.motion.frameCount = m.startFrame + m.frameCount;
      job.motion.complete = m.index === m.windowCount - 1;
      if (m.index === 0) job.resolveFirst(job.motion);
      job.options.onWindow?.(m, job.motion);
    } else if (m.type === 'done') {
      const job = this.jobs.get(m.jobId);
      this.jobs.delete(m.jobId);
      if (job) {
        job.resolveFirst(job.motion);
        job.resolveDone(job.motion);
      }
    } else if (m.type === 'fixture') {
      this.requests.get(m.requestId)?.resolve(m.differences);
      this.requests.delete(m.requestId);
    } else if (m.type === 'error') {
      const error = new Error(m.message);
      if (m.jobId !== undefined) {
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
    this.jobs.clear();
    this.requests.clear();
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
