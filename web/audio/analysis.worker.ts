// The analysis Web Worker: all DSP of the browser app runs here and in the feature worker
// it starts, never on the UI thread. A song at any rate but 22050 Hz is resampled here and
// sent on piece by piece to the feature worker (features.worker.ts), which computes the
// features meanwhile, so the two stages share two cores instead of following each other;
// where a worker cannot start a worker (or it fails), this worker runs analyzeSamples (the
// code the Node CLI runs) alone. Both ways give bit-identical results.
import {
  analysisSampleCount,
  analyzeSamples,
  checkAnalysisInput,
  resampleToAnalysisRate,
  type AnalysisProgress,
  type AudioAnalysis,
} from './analyze.ts';
import { ANALYSIS_SAMPLE_RATE_HZ } from './constants.ts';
import { AudioAnalysisError, abortedError, isAudioAnalysisError } from './errors.ts';
import { LiveAnalysis } from './live-analysis.ts';
import {
  analysisFailure,
  analysisPayload,
  isFeatureResponse,
  isWorkerRequest,
  type AnalysisPayload,
  type FeatureRequest,
  type LiveRequest,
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
  const streaming = new AbortController();
  let failure: Error | null = null;
  const done = new Promise<AnalysisPayload>((resolve, reject) => {
    featureJobs.set(id, { resolve, reject, onProgress });
  });
  // The feature worker's error (bad samples, lost worker) stops the resampling at once.
  done.catch((error: Error) => {
    failure = error;
    streaming.abort();
  });
  const cancel = (): void => {
    streaming.abort();
    if (!featureJobs.has(id)) return;
    featureJobs.get(id)?.reject(abortedError());
    featureJobs.delete(id);
    sendFeatures(worker, { type: 'cancel', id });
  };
  signal.addEventListener('abort', cancel, { once: true });
  try {
    sendFeatures(worker, { type: 'start', id, totalSamples: analysisSampleCount(channels[0].length, sampleRateHz), durationSeconds });
    await resampleToAnalysisRate(channels, sampleRateHz, { signal: streaming.signal }, () => undefined, (samples) => {
      const whole = samples.byteOffset === 0 && samples.byteLength === samples.buffer.byteLength;
      sendFeatures(worker, { type: 'samples', id, samples }, whole ? [samples.buffer as ArrayBuffer] : []);
    });
    sendFeatures(worker, { type: 'end', id });
    // The features' last frames and the whole-song steps; an abort meanwhile still cancels.
    return await done;
  } catch (error) {
    if (failure) throw failure;
    cancel();
    throw error;
  } finally {
    signal.removeEventListener('abort', cancel);
  }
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
    const { payload, transfer } = analysisPayload(result, decodeWarnings);
    markJourney('audio:job-done');
    scope.postMessage({ type: 'result', id, result: payload }, transfer);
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
  } else if (message.type === 'cancel') running.get(message.id)?.abort();
  else if (message.type !== 'analyze') live(message);
  else void analyze(message.id, message.channels, message.sampleRateHz, message.decodeWarnings);
});
