// The analysis Web Worker: all DSP of the browser app runs here, never on the UI thread.
// It runs analyzeSamples (the code the Node CLI runs) on the decoded channels it is sent.
import { analyzeSamples } from './analyze.ts';
import { isAudioAnalysisError } from './errors.ts';
import { LiveAnalysis } from './live-analysis.ts';
import { isWorkerRequest, type AnalysisPayload, type LiveRequest, type WorkerResponse } from './worker-protocol.ts';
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

async function analyze(id: number, channels: Float32Array[], sampleRateHz: number, decodeWarnings: string[]): Promise<void> {
  const controller = new AbortController();
  running.set(id, controller);
  markJourney('audio:job-start');
  try {
    const result = await analyzeSamples(channels, sampleRateHz, {
      signal: controller.signal,
      onProgress: (progress) => scope.postMessage({ type: 'progress', id, progress }),
    });
    const payload: AnalysisPayload = {
      ...result,
      layout: result.layout.map((b) => ({ ...b })),
      warnings: [...decodeWarnings, ...result.warnings],
    };
    markJourney('audio:job-done');
    scope.postMessage({ type: 'result', id, result: payload }, [
      payload.analysis.buffer,
      payload.motion.buffer,
      payload.beatFrames.buffer,
      payload.beatTimesSeconds.buffer,
    ] as Transferable[]);
  } catch (error) {
    if (isAudioAnalysisError(error)) scope.postMessage({ type: 'error', id, code: error.code, userMessage: error.userMessage });
    else {
      const detail = error instanceof Error ? error.message : String(error);
      scope.postMessage({ type: 'error', id, code: 'internal', userMessage: `The audio analysis failed unexpectedly (${detail}). Please report this with the file you used.` });
    }
  } finally {
    running.delete(id);
  }
}

scope.addEventListener('message', (event) => {
  const message = event.data;
  if (!isWorkerRequest(message)) return;
  if (message.type === 'cancel') running.get(message.id)?.abort();
  else if (message.type !== 'analyze') live(message);
  else void analyze(message.id, message.channels, message.sampleRateHz, message.decodeWarnings);
});
