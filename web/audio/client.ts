// The UI thread's handle on audio analysis: decodes with the browser, sends the samples
// to the analysis worker, resolves with the features. Create once, dispose() when done.
import type { AnalysisProgress } from './analyze.ts';
import { decodeInBrowser, decodePartsInBrowser, inspectForDecode, type InspectedFile } from './decode-browser.ts';
import { AudioAnalysisError, abortedError, type AudioErrorCode } from './errors.ts';
import type { LiveAnalysisBatch } from './live-analysis.ts';
import { isWorkerResponse, type AnalysisPayload, type AnalyzeRequest, type ConfigureRequest, type WorkerRequest } from './worker-protocol.ts';

export type { LiveAnalysisBatch } from './live-analysis.ts';

/** A live analysis in the worker (AudioAnalyzerClient.openLive). */
export interface LiveAnalysisHandle {
  /** Microphone samples (mono, the rate given to openLive), transferred (what the page itself has; the microphone's go through the port given to openLive). */
  push(samples: Float32Array): void;
  stop(): void;
}

export type { AnalysisPayload } from './worker-protocol.ts';
export { decodeInBrowser, inspectForDecode } from './decode-browser.ts';

export interface ClientAnalyzeOptions {
  onProgress?: (progress: AnalysisProgress) => void;
  signal?: AbortSignal;
}

interface Pending {
  resolve(result: AnalysisPayload): void;
  reject(error: Error): void;
  onProgress?: (progress: AnalysisProgress) => void;
}

export class AudioAnalyzerClient {
  private readonly worker: Worker;
  private readonly pending = new Map<number, Pending>();
  private readonly live = new Map<number, { onBatch: (batch: LiveAnalysisBatch) => void; onError: (userMessage: string) => void }>();
  private nextId = 1;
  private disposed = false;

  /**
   * `oneWorker`: analyse in the analysis worker alone, one stage after the other, instead of
   * with its feature worker beside it (for a page that must leave a core free, and the
   * benchmark's comparison; the feature worker is then not started). The results are the
   * same either way.
   */
  constructor(options: { oneWorker?: boolean } = {}) {
    this.worker = new Worker(new URL('./analysis.worker.ts', import.meta.url), { type: 'module' });
    const configure: ConfigureRequest = { type: 'configure', id: 0, oneWorker: options.oneWorker ?? false };
    this.worker.postMessage(configure);
    this.worker.addEventListener('message', (event: MessageEvent<unknown>) => this.onMessage(event.data));
    this.worker.addEventListener('error', (event) => this.failAll('internal', `The audio analysis worker failed (${event.message || 'could not start'}). Reload the page and try again.`));
  }

  /** Decodes a file (or its bytes) and analyses it. Rejects with AudioAnalysisError. */
  async analyzeFile(file: Blob | ArrayBuffer, name: string, options: ClientAnalyzeOptions = {}): Promise<AnalysisPayload> {
    const bytes = file instanceof ArrayBuffer ? file : await file.arrayBuffer();
    const inspected = inspectForDecode(bytes, name);
    const streamed = await this.analyzeWhileDecoding(bytes, name, inspected, () => undefined, options);
    if (streamed) return streamed.analysis;
    const decoded = await decodeInBrowser(bytes, name, inspected);
    return this.analyzeChannels(decoded.channels, decoded.sampleRateHz, options, decoded.warnings);
  }

  /**
   * An MP3 that can be decoded in parts (inspected.parts) analysed while it decodes: each
   * part's samples go to the worker (and to `onPiece`, e.g. a playback buffer) as soon as
   * the part is decoded. Resolves once decoding is done, with the analysis still under way;
   * null where the file must be decoded whole instead (no parts, or they did not join up).
   * The result is the same as decodeInBrowser + analyzeChannels.
   */
  async analyzeWhileDecoding(
    bytes: ArrayBuffer,
    name: string,
    inspected: InspectedFile,
    onPiece: (channels: readonly Float32Array<ArrayBuffer>[], offset: number) => void,
    options: ClientAnalyzeOptions = {},
  ): Promise<{ analysis: Promise<AnalysisPayload> } | null> {
    const plan = inspected.parts;
    if (!plan) return null;
    if (this.disposed) throw new Error('AudioAnalyzerClient is disposed');
    options.signal?.throwIfAborted();
    const id = this.nextId++;
    const analysis = new Promise<AnalysisPayload>((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress: options.onProgress });
    });
    // The worker may refuse the song while it is still decoding, before anyone awaits this.
    analysis.catch(() => undefined);
    const cancel = (): void => this.worker.postMessage({ type: 'cancel', id } satisfies WorkerRequest);
    options.signal?.addEventListener('abort', cancel, { once: true });
    this.worker.postMessage({ type: 'stream-open', id, sampleRateHz: plan.sampleRateHz, channelCount: plan.channelCount, totalSamples: plan.totalSamples } satisfies WorkerRequest);
    let warnings: string[] | null;
    try {
      warnings = await decodePartsInBrowser(bytes, name, inspected, (channels, offset) => {
        onPiece(channels, offset);
        const buffers = [...new Set(channels.map((c) => c.buffer))];
        this.worker.postMessage({ type: 'stream-samples', id, channels } satisfies WorkerRequest, buffers as Transferable[]);
      }, options.signal);
    } catch (error) {
      this.dropStream(id, cancel, options.signal);
      throw error;
    }
    if (!warnings) {
      this.dropStream(id, cancel, options.signal);
      return null;
    }
    this.worker.postMessage({ type: 'stream-close', id, decodeWarnings: warnings } satisfies WorkerRequest);
    const settled = (): void => options.signal?.removeEventListener('abort', cancel);
    analysis.then(settled, settled);
    return { analysis };
  }

  /** A stream given up: the worker drops it, and its result is awaited by no one. */
  private dropStream(id: number, cancel: () => void, signal: AbortSignal | undefined): void {
    signal?.removeEventListener('abort', cancel);
    this.pending.delete(id);
    cancel();
  }

  /** Analyses channels already decoded; the arrays are transferred (unusable afterwards). */
  analyzeChannels(channels: Float32Array[], sampleRateHz: number, options: ClientAnalyzeOptions = {}, decodeWarnings: string[] = []): Promise<AnalysisPayload> {
    if (this.disposed) return Promise.reject(new Error('AudioAnalyzerClient is disposed'));
    if (options.signal?.aborted) return Promise.reject(abortedError());
    const id = this.nextId++;
    return new Promise<AnalysisPayload>((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress: options.onProgress });
      options.signal?.addEventListener('abort', () => this.worker.postMessage({ type: 'cancel', id }), { once: true });
      const request: AnalyzeRequest = { type: 'analyze', id, channels, sampleRateHz, decodeWarnings };
      // Transfer distinct buffers only (a mono file duplicated into two channels shares one).
      const buffers = [...new Set(channels.map((c) => c.buffer))];
      this.worker.postMessage(request, buffers as Transferable[]);
    });
  }

  /**
   * Starts a live analysis in the worker (microphone samples at `sampleRateHz`, as
   * Float32Array messages on `samples`, a port the worker takes over, or pushed); each
   * chunk's result comes to `onBatch`; errors to `onError` with a user message.
   */
  openLive(sampleRateHz: number, onBatch: (batch: LiveAnalysisBatch) => void, onError: (userMessage: string) => void, samples: MessagePort): LiveAnalysisHandle {
    if (this.disposed) throw new Error('AudioAnalyzerClient is disposed');
    const id = this.nextId++;
    this.live.set(id, { onBatch, onError });
    this.worker.postMessage({ type: 'live-start', id, sampleRateHz, samples } satisfies WorkerRequest, [samples]);
    return {
      push: (samples) => {
        if (this.live.has(id)) this.worker.postMessage({ type: 'live-samples', id, samples } satisfies WorkerRequest, [samples.buffer]);
      },
      stop: () => {
        if (!this.live.delete(id) || this.disposed) return;
        this.worker.postMessage({ type: 'live-stop', id } satisfies WorkerRequest);
      },
    };
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.worker.terminate();
    this.failAll('aborted', 'The analysis was cancelled.');
  }

  private onMessage(message: unknown): void {
    if (!isWorkerResponse(message)) return;
    const live = this.live.get(message.id);
    if (live) {
      if (message.type === 'live-batch') live.onBatch(message.batch);
      else if (message.type === 'error') {
        this.live.delete(message.id);
        live.onError(message.userMessage);
      }
      return;
    }
    const pending = this.pending.get(message.id);
    if (!pending) return;
    if (message.type === 'live-batch') return;
    if (message.type === 'progress') {
      pending.onProgress?.(message.progress);
      return;
    }
    this.pending.delete(message.id);
    if (message.type === 'result') pending.resolve(message.result);
    else pending.reject(message.code === 'internal' ? new Error(message.userMessage) : new AudioAnalysisError(message.code, message.userMessage));
  }

  private failAll(code: AudioErrorCode | 'internal', userMessage: string): void {
    for (const live of this.live.values()) live.onError(userMessage);
    this.live.clear();
    for (const [id, pending] of this.pending) {
      this.pending.delete(id);
      pending.reject(code === 'internal' ? new Error(userMessage) : new AudioAnalysisError(code, userMessage));
    }
  }
}
