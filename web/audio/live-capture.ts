// The microphone for live mode: asks for it (no echo cancellation, noise suppression or
// automatic gain: they would bend the music's dynamics, which the onset envelope reads),
// taps it with an AudioWorklet, which posts mono blocks straight to the analysis worker
// (a MessagePort of a channel whose other end the worker holds). `stop()` ends the
// track, so the browser's recording indicator goes off. Nothing is recorded or sent:
// each block goes to the analysis worker and is dropped there once analysed.
import captureWorkletUrl from './live-capture.worklet.ts?worker&url';

export type MicrophoneErrorCode = 'unsupported' | 'denied' | 'no-microphone' | 'busy' | 'failed';

export class MicrophoneError extends Error {
  constructor(readonly code: MicrophoneErrorCode, readonly userMessage: string) {
    super(userMessage);
    this.name = 'MicrophoneError';
  }
}

const AFTER = 'Songs from files work as before.';

/** The user's words for why the microphone could not be opened. */
export function microphoneError(error: unknown): MicrophoneError {
  if (error instanceof MicrophoneError) return error;
  const name = error instanceof DOMException || error instanceof Error ? error.name : '';
  if (name === 'NotAllowedError' || name === 'SecurityError') {
    return new MicrophoneError('denied', `Microphone access was refused, so live mode cannot listen. To use it, allow the microphone for this page in the browser's site settings, then press Listen again. ${AFTER}`);
  }
  if (name === 'NotFoundError' || name === 'OverconstrainedError') {
    return new MicrophoneError('no-microphone', `No microphone was found. Connect one (or choose it in the system's sound settings), then press Listen again. ${AFTER}`);
  }
  if (name === 'NotReadableError' || name === 'AbortError') {
    return new MicrophoneError('busy', `The microphone could not be opened: another program may be using it. Close that program, then press Listen again. ${AFTER}`);
  }
  const detail = error instanceof Error ? error.message : String(error);
  return new MicrophoneError('failed', `Live mode could not start the microphone (${detail}). Reload the page and press Listen again. ${AFTER}`);
}

export interface MicrophoneCapture {
  readonly sampleRateHz: number;
  /** The live clock now: seconds since the first sample heard (audio time, not wall time). */
  nowSeconds(): number;
  /** The microphone's track is live (false after stop, or when the device went away). */
  readonly live: boolean;
  stop(): Promise<void>;
}

export const MICROPHONE_CONSTRAINTS: MediaStreamConstraints = Object.freeze({
  audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false },
  video: false,
});

/**
 * Asks for the microphone and starts the tap, whose mono blocks (Float32Array at the
 * context's rate, transferred) go to `samplesTo`. Rejects with MicrophoneError.
 */
export async function openMicrophone(samplesTo: MessagePort, onEnded: () => void): Promise<MicrophoneCapture> {
  if (!navigator.mediaDevices?.getUserMedia || typeof AudioWorkletNode === 'undefined') {
    throw new MicrophoneError('unsupported', `This browser gives this page no access to a microphone (it needs a secure https:// page and a current browser). ${AFTER}`);
  }
  let stream: MediaStream;
  try {
    stream = await navigator.mediaDevices.getUserMedia(MICROPHONE_CONSTRAINTS);
  } catch (error) {
    throw microphoneError(error);
  }
  const context = new AudioContext({ latencyHint: 'interactive' });
  const stopTracks = (): void => stream.getTracks().forEach((t) => t.stop());
  try {
    await context.audioWorklet.addModule(captureWorkletUrl);
    const source = context.createMediaStreamSource(stream);
    const tap = new AudioWorkletNode(context, 'live-capture', { numberOfInputs: 1, numberOfOutputs: 1, channelCountMode: 'max' });
    // Pulled by the graph through a silent gain: nothing reaches the speakers.
    const mute = context.createGain();
    mute.gain.value = 0;
    source.connect(tap).connect(mute).connect(context.destination);
    await context.resume();
    let firstFrame: number | null = null;
    const rate = context.sampleRate;
    tap.port.onmessage = (event: MessageEvent<{ startFrame: number }>) => {
      firstFrame ??= event.data.startFrame;
    };
    tap.port.postMessage({ samplesTo }, [samplesTo]);
    const track = stream.getAudioTracks()[0];
    let live = true;
    track?.addEventListener('ended', () => {
      live = false;
      onEnded();
    });
    return {
      sampleRateHz: rate,
      nowSeconds: () => (firstFrame === null ? 0 : context.currentTime - firstFrame / rate),
      get live() {
        return live && track?.readyState === 'live';
      },
      stop: async () => {
        live = false;
        tap.port.onmessage = null;
        stopTracks();
        source.disconnect();
        tap.disconnect();
        await context.close();
      },
    };
  } catch (error) {
    stopTracks();
    void context.close();
    throw microphoneError(error);
  }
}
