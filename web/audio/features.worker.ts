// The feature worker: the analysis worker's second pair of hands. It takes a song's
// 22050 Hz samples piece by piece while the analysis worker is still resampling the rest,
// computes the spectra and features of every frame whose samples are in (MonoFeatureStream,
// the arithmetic analyzeMono runs), and at the end the whole-song steps (Δ, CENS, onset,
// tempo, beats, pooling). Bit-identical to analyzeSamples on the same channels.
import { MonoFeatureStream, analysisProgress } from './analyze.ts';
import { analysisFailure, analysisPayload, isFeatureRequest, type FeatureRequest, type FeatureResponse } from './worker-protocol.ts';
import { markJourney } from '../util/journey-marks.ts';

interface WorkerScope {
  postMessage(message: FeatureResponse, transfer?: Transferable[]): void;
  addEventListener(type: 'message', listener: (event: MessageEvent<unknown>) => void): void;
}

const scope = self as unknown as WorkerScope;
/** Each song's stream, and the frame count its last progress message reported. */
const jobs = new Map<number, { stream: MonoFeatureStream; reported: number }>();
/** Progress is sent at most this often (in frames), so a small piece does not cost a message. */
const PROGRESS_FRAMES = 1024;

function fail(id: number, error: unknown): void {
  jobs.delete(id);
  scope.postMessage({ type: 'error', id, ...analysisFailure(error) });
}

function handle(message: FeatureRequest): void {
  const { id } = message;
  if (message.type === 'cancel') {
    jobs.delete(id);
    return;
  }
  try {
    if (message.type === 'start') {
      markJourney('audio:features-start');
      jobs.set(id, { stream: new MonoFeatureStream(message.totalSamples, message.durationSeconds), reported: 0 });
      return;
    }
    const job = jobs.get(id);
    if (!job) return; // cancelled, or failed already
    const { stream } = job;
    if (message.type === 'samples') {
      stream.append(message.samples);
      stream.computeFrames();
      if (stream.framesComputed - job.reported >= PROGRESS_FRAMES) {
        job.reported = stream.framesComputed;
        scope.postMessage({ type: 'progress', id, progress: analysisProgress('spectrum', stream.framesComputed / stream.frameCount) });
      }
      return;
    }
    jobs.delete(id);
    const result = stream.finish((progress) => scope.postMessage({ type: 'progress', id, progress }));
    const { payload, transfer } = analysisPayload(result);
    markJourney('audio:features-done');
    scope.postMessage({ type: 'result', id, result: payload }, transfer);
  } catch (error) {
    fail(id, error);
  }
}

scope.addEventListener('message', (event) => {
  if (isFeatureRequest(event.data)) handle(event.data);
});
