// The UI thread's handle on audio analysis: decodes with the browser, sends the samples
// to the analysis worker, resolves with the features. Create once, dispose() when done.
import type { AnalysisProgress } from './analyze.ts';
import { decodeInBrowser } from './decode-browser.ts';
import { AudioAnalysisError, abortedError, type AudioErrorCode } from './errors.ts';
import { isWorkerResponse, type AnalysisPayload, type AnalyzeRequest } from './worker-protocol.ts';

export type { AnalysisPayload } from './worker-protocol.ts';
export { decodeInBrowser } from './decode-browser.ts';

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
  private nextId = 1;
  private disposed = false;

  constructor() {
    this.worker = new Worker(new URL('./analysis.worker.ts', import.meta.url), { type: 'module' });
    this.worker.addEventListener('message', (event: MessageEvent<unknown>) => this.onMessage(event.data));
    this.worker.addEventListener('error', (event) => this.failAll('internal', `The audio analysis worker failed (${event.message || 'could not start'}). Reload the page and try again.`));
  }

  /** Decodes a file (or its bytes) and analyses it. Rejects with AudioAnalysisError. */
  async analyzeFile(file: Blob | ArrayBuffer, name: string, options: ClientAnalyzeOptions = {}): Promise<AnalysisPayload> {
    const bytes = file instanceof ArrayBuffer ? file : await file.arrayBuffer();
    const decoded = await decodeInBrowser(bytes, name);
    return this.analyzeChannels(decoded.channels, decoded.sampleRateHz, options, decoded.warnings);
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

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.worker.terminate();
    this.failAll('aborted', 'The analysis was cancelled.');
  }

  private onMessage(message: unknown): void {
    if (!isWorkerResponse(message)) return;
    const pending = this.pending.get(message.id);
    if (!pending) return;
    if (message.type === 'progress') {
      pending.onProgress?.(message.progress);
      return;
    }
    this.pending.delete(message.id);
    if (message.type === 'result') pending.resolve(message.result);
    else pending.reject(message.code === 'internal' ? new Error(message.userMessage) : new AudioAnalysisError(message.code, message.userMessage));
  }

  private failAll(code: AudioErrorCode | 'internal', userMessage: string): void {
    for (const [id, pending] of this.pending) {
      this.pending.delete(id);
      pending.reject(code === 'internal' ? new Error(userMessage) : new AudioAnalysisError(code, userMessage));
    }
  }
}
