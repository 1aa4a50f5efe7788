// The analysis Web Worker: all DSP of the browser app runs here and in the feature worker
// it starts, never on the UI thread. A song at any rate but 22050 Hz is resampled here and
// sent on piece by piece to the feature worker (features.worker.ts), which computes the
// features meanwhile, so the two stages share two cores instead of following each other;
// where a worker cannot start a worker (or it fails), this worker runs analyzeSamples (the
// code the Node CLI runs) alone. Both ways give bit-identical results.
import {
  RESAMPLE_CHUNK,
  analysisSampleCount,
  analyzeSamples,
  checkAnalysisInput,
  checkAnalysisShape,
  resampleToAnalysisRate,
  type AnalysisProgress,
  type AudioAnalysis,
} from './analyze.ts';
import { ANALYSIS_SAMPLE_RATE_HZ } from './constants.ts';
import { AudioAnalysisError, abortedError, corruptError, isAudioAnalysisError } from './errors.ts';
import { StreamingResampler, downmixToMono } from './resample.ts';
import { LiveAnalysis } from './live-analysis.ts';
import {
  analysisFailure,
  analysisPayload,
  isFeatureResponse,
  isWorkerRequest,
  type AnalysisPayload,
  type FeatureRequest,
  type LiveRequest,
  type StreamRequest,
  type WorkerResponse,
} from './worker-protocol.ts';
import { markJourney } from '../util/journey-marks.ts';

markJourney('audio:worker-start');

interface WorkerScope {
  postMessage(message: WorkerResponse, transfer?: Transferable[]): void;
  addEventListener(type: 'message', listener: (event: MessageEvent<unknown>) => void): void;
}

const scope = self as unknown as WorkerScope;
const running = new Map<number, AbortController>();
const listening = new Map<number, LiveAnalysis>();
/** Each live analysis' port, on which the microphone's AudioWorklet posts its blocks. */
const samplePorts = new Map<number, MessagePort>();

function stopLive(id: number): void {
  listening.delete(id);
  samplePorts.get(id)?.close();
  samplePorts.delete(id);
}

function live(message: LiveRequest): void {
  try {
    if (message.type === 'live-start') {
      listening.set(message.id, new LiveAnalysis(message.sampleRateHz));
      samplePorts.set(message.id, message.samples);
      message.samples.onmessage = (event: MessageEvent<Float32Array>) => live({ type: 'live-samples', id: message.id, samples: event.data });
    } else if (message.type === 'live-stop') stopLive(message.id);
    else {
      const batch = listening.get(message.id)?.push(message.samples);
      if (batch) scope.postMessage({ type: 'live-batch', id: message.id, batch }, [batch.motion.buffer] as Transferable[]);
    }
  } catch (error) {
    stopLive(message.id);
    const userMessage = isAudioAnalysisError(error) ? error.userMessage : `The live analysis failed unexpectedly (${error instanceof Error ? error.message : String(error)}). Press Listen to start again.`;
    scope.postMessage({ type: 'error', id: message.id, code: isAudioAnalysisError(error) ? error.code : 'internal', userMessage });
  }
}

/** The feature worker lost (it could not start, or crashed): the job falls back to this worker alone. */
class FeatureWorkerLost extends Error {}

interface FeatureJob {
  resolve(result: AnalysisPayload): void;
  reject(error: Error): void;
  onProgress(progress: AnalysisProgress): void;
}

const featureJobs = new Map<number, FeatureJob>();
/**
 * Started when the client's first message (configure) says two workers, at this worker's
 * start, so that a song's processing fetches nothing (started with the first song instead,
 * its script was fetched while the song was processed, and the page's engine was ready no
 * sooner: docs/JOURNEY.md). null where it cannot run or is not wanted.
 */
let features: Worker | null = null;

function startFeatureWorker(): Worker | null {
  if (typeof Worker === 'undefined') return null; // a browser whose workers cannot start workers
  try {
    const worker = new Worker(new URL('./features.worker.ts', import.meta.url), { type: 'module' });
    worker.addEventListener('message', (event: MessageEvent<unknown>) => {
      const message = event.data;
      if (!isFeatureResponse(message)) return;
      const job = featureJobs.get(message.id);
      if (!job) return;
      if (message.type === 'progress') return job.onProgress(message.progress);
      featureJobs.delete(message.id);
      if (message.type === 'result') job.resolve(message.result);
      else job.reject(message.code === 'internal' ? new Error(message.userMessage) : new AudioAnalysisError(message.code, message.userMessage));
    });
    worker.addEventListener('error', (event) => {
      event.preventDefault();
      lose(worker, `the feature worker failed (${event.message || 'could not start'})`);
    });
    return worker;
  } catch {
    return null;
  }
}

function lose(worker: Worker, reason: string): void {
  worker.terminate();
  if (features === worker) features = null;
  for (const job of featureJobs.values()) job.reject(new FeatureWorkerLost(reason));
  featureJobs.clear();
}

/** Posts to the feature worker; typed, so that only its protocol's messages go there. */
function sendFeatures(worker: Worker, message: FeatureRequest, transfer: Transferable[] = []): void {
  worker.postMessage(message, transfer);
}

/**
 * One song's features computed by the feature worker from the 22050 Hz pieces `send` gets
 * (in order, `totalSamples` in all), then `end`. Its failure (bad samples, a lost worker)
 * aborts `streaming` at once; an abort of `signal` cancels it.
 */
class FeatureFeed {
  readonly streaming = new AbortController();
  private failure: Error | null = null;
  private readonly done: Promise<AnalysisPayload>;
  private readonly cancel: () => void;

  constructor(
    private readonly worker: Worker,
    private readonly id: number,
    totalSamples: number,
    durationSeconds: number,
    private readonly signal: AbortSignal,
    onProgress: (progress: AnalysisProgress) => void,
  ) {
    this.done = new Promise<AnalysisPayload>((resolve, reject) => {
      featureJobs.set(id, { resolve, reject, onProgress });
    });
    this.done.catch((error: Error) => {
      this.failure = error;
      this.streaming.abort();
    });
    this.cancel = (): void => {
      this.streaming.abort();
      if (!featureJobs.has(id)) return;
      featureJobs.get(id)?.reject(abortedError());
      featureJobs.delete(id);
      sendFeatures(worker, { type: 'cancel', id });
    };
    signal.addEventListener('abort', this.cancel, { once: true });
    sendFeatures(worker, { type: 'start', id, totalSamples, durationSeconds });
  }

  send(samples: Float32Array): void {
    if (samples.length === 0 || this.streaming.signal.aborted) return;
    const whole = samples.byteOffset === 0 && samples.byteLength === samples.buffer.byteLength;
    sendFeatures(this.worker, { type: 'samples', id: this.id, samples }, whole ? [samples.buffer as ArrayBuffer] : []);
  }

  /** The features' last frames and the whole-song steps; an abort meanwhile still cancels. */
  async end(): Promise<AnalysisPayload> {
    try {
      if (this.streaming.signal.aborted) throw this.failure ?? abortedError();
      sendFeatures(this.worker, { type: 'end', id: this.id });
      return await this.done;
    } finally {
      this.signal.removeEventListener('abort', this.cancel);
    }
  }

  /** What went wrong while feeding: the feature worker's own error first. */
  fail(error: unknown): Error {
    this.signal.removeEventListener('abort', this.cancel);
    if (this.failure) return this.failure;
    this.cancel();
    return error instanceof Error ? error : new Error(String(error));
  }
}

/** Resamples here while the feature worker computes the features of what it has so far. */
async function analyzeInTwoWorkers(
  worker: Worker,
  id: number,
  channels: Float32Array[],
  sampleRateHz: number,
  signal: AbortSignal,
  onProgress: (progress: AnalysisProgress) => void,
): Promise<AnalysisPayload> {
  const durationSeconds = checkAnalysisInput(channels, sampleRateHz);
  if (signal.aborted) throw abortedError();
  const feed = new FeatureFeed(worker, id, analysisSampleCount(channels[0].length, sampleRateHz), durationSeconds, signal, onProgress);
  try {
    await resampleToAnalysisRate(channels, sampleRateHz, { signal: feed.streaming.signal }, () => undefined, (samples) => feed.send(samples));
  } catch (error) {
    throw feed.fail(error);
  }
  return feed.end();
}

/**
 * A song that arrives in pieces while it is being decoded (stream-open, stream-samples,
 * stream-close): each piece is downmixed, resampled and fed to the feature worker at once.
 * The mono downmix is kept, so that where the feature worker is lost (or was never there,
 * or the song is at 22050 Hz already) analyzeSamples runs on it at the close: the same
 * result as analyzeSamples on the whole decoded channels, in every case.
 */
class StreamJob {
  readonly controller = new AbortController();
  private readonly mono: Float32Array;
  private written = 0;
  /** The feature worker's feed and the resampler that fills it; null: analyzeSamples alone at the close. */
  private readonly pipe: { readonly feed: FeatureFeed; readonly resampler: StreamingResampler } | null;
  private readonly onProgress: (progress: AnalysisProgress) => void;

  constructor(
    readonly id: number,
    private readonly sampleRateHz: number,
    private readonly channelCount: number,
    private readonly totalSamples: number,
  ) {
    const durationSeconds = checkAnalysisShape(channelCount, totalSamples, sampleRateHz);
    this.mono = new Float32Array(totalSamples);
    this.onProgress = (progress) => scope.postMessage({ type: 'progress', id, progress });
    const worker = sampleRateHz === ANALYSIS_SAMPLE_RATE_HZ ? null : features;
    this.pipe = worker
      ? { feed: new FeatureFeed(worker, id, analysisSampleCount(totalSamples, sampleRateHz), durationSeconds, this.controller.signal, this.onProgress), resampler: new StreamingResampler(sampleRateHz, ANALYSIS_SAMPLE_RATE_HZ) }
      : null;
  }

  push(channels: Float32Array[]): void {
    if (channels.length !== this.channelCount) throw corruptError('audio', new Error(`a piece of ${channels.length} channels in a ${this.channelCount}-channel song`));
    const length = channels[0].length;
    if (channels.some((c) => c.length !== length)) throw corruptError('audio', new Error('channels differ in length'));
    if (this.written + length > this.totalSamples) throw corruptError('audio', new Error(`more than the ${this.totalSamples} samples announced`));
    const mono = this.mono.subarray(this.written, this.written + length);
    mono.set(downmixToMono(channels));
    this.written += length;
    if (!this.pipe || this.pipe.feed.streaming.signal.aborted) return;
    const { feed, resampler } = this.pipe;
    // In the resampler's own chunk size, so that the feature worker starts on the first one meanwhile.
    for (let start = 0; start < length; start += RESAMPLE_CHUNK) feed.send(resampler.push(mono.subarray(start, Math.min(length, start + RESAMPLE_CHUNK))));
  }

  async close(): Promise<AudioAnalysis | AnalysisPayload> {
    if (this.written !== this.totalSamples) throw corruptError('audio', new Error(`${this.written} of the ${this.totalSamples} samples announced`));
    const alone = (): Promise<AudioAnalysis> => analyzeSamples(this.mono, this.sampleRateHz, { signal: this.controller.signal, onProgress: this.onProgress });
    if (!this.pipe) return alone();
    const { feed, resampler } = this.pipe;
    try {
      feed.send(resampler.flush());
      return await feed.end();
    } catch (error) {
      const failure = feed.fail(error);
      if (failure instanceof FeatureWorkerLost) return alone();
      throw failure;
    }
  }
}

const streams = new Map<number, StreamJob>();

function stream(message: StreamRequest): void {
  const { id } = message;
  try {
    if (message.type === 'stream-open') {
      markJourney('audio:job-start');
      const job = new StreamJob(id, message.sampleRateHz, message.channelCount, message.totalSamples);
      streams.set(id, job);
      running.set(id, job.controller);
      return;
    }
    const job = streams.get(id);
    if (!job) return; // cancelled or failed: what is still on its way is dropped
    if (message.type === 'stream-samples') return job.push(message.channels);
    streams.delete(id);
    void job.close().then(
      (result) => post(id, result, message.decodeWarnings),
      (error: unknown) => scope.postMessage({ type: 'error', id, ...analysisFailure(error) }),
    ).finally(() => running.delete(id));
  } catch (error) {
    streams.get(id)?.controller.abort();
    streams.delete(id);
    running.delete(id);
    scope.postMessage({ type: 'error', id, ...analysisFailure(error) });
  }
}

function post(id: number, result: AudioAnalysis | AnalysisPayload, decodeWarnings: string[]): void {
  const { payload, transfer } = analysisPayload(result, decodeWarnings);
  markJourney('audio:job-done');
  scope.postMessage({ type: 'result', id, result: payload }, transfer);
}

async function analyze(id: number, channels: Float32Array[], sampleRateHz: number, decodeWarnings: string[]): Promise<void> {
  const controller = new AbortController();
  running.set(id, controller);
  markJourney('audio:job-start');
  try {
    const onProgress = (progress: AnalysisProgress): void => scope.postMessage({ type: 'progress', id, progress });
    const alone = (): Promise<AudioAnalysis> => analyzeSamples(channels, sampleRateHz, { signal: controller.signal, onProgress });
    const worker = sampleRateHz === ANALYSIS_SAMPLE_RATE_HZ ? null : features;
    const result: AudioAnalysis | AnalysisPayload = worker
      ? await analyzeInTwoWorkers(worker, id, channels, sampleRateHz, controller.signal, onProgress).catch((error: unknown): Promise<AudioAnalysis> => {
        if (error instanceof FeatureWorkerLost) return alone();
        throw error;
      })
      : await alone();
    post(id, result, decodeWarnings);
  } catch (error) {
    scope.postMessage({ type: 'error', id, ...analysisFailure(error) });
  } finally {
    running.delete(id);
  }
}

scope.addEventListener('message', (event) => {
  const message = event.data;
  if (!isWorkerRequest(message)) return;
  if (message.type === 'configure') {
    if (!message.oneWorker && !features) features = startFeatureWorker();
  } else if (message.type === 'cancel') {
    running.get(message.id)?.abort();
    streams.delete(message.id);
  } else if (message.type === 'stream-open' || message.type === 'stream-samples' || message.type === 'stream-close') stream(message);
  else if (message.type !== 'analyze') live(message);
  else void analyze(message.id, message.channels, message.sampleRateHz, message.decodeWarnings);
});
