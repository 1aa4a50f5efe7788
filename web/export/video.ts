// Video of the dance with the song's audio: the render canvas's captureStream() plus the
// song played through a MediaStreamAudioDestinationNode, recorded by MediaRecorder as
// WebM. It runs in real time: the frames are drawn from the recording's own audio clock,
// so picture and sound stay in sync in the file.

export interface VideoExportOptions {
  readonly canvas: HTMLCanvasElement;
  readonly audio: AudioBuffer;
  readonly startSeconds: number;
  readonly durationSeconds: number;
  /** Draws the scene for this song time onto `canvas`. */
  renderAt(timeSeconds: number): void;
  readonly frameRate?: number;
  /** Also play the recording aloud (off in tests and when muted). */
  readonly audible?: boolean;
  readonly signal?: AbortSignal;
  onProgress?(fraction: number): void;
}

const MIME_TYPES = ['video/webm;codecs=vp9,opus', 'video/webm;codecs=vp8,opus', 'video/webm'];

/** The WebM type this browser records, or null when it records none. */
export function supportedVideoType(): string | null {
  if (typeof MediaRecorder === 'undefined') return null;
  return MIME_TYPES.find((type) => MediaRecorder.isTypeSupported(type)) ?? null;
}

export async function recordDanceVideo(options: VideoExportOptions): Promise<Blob> {
  const mimeType = supportedVideoType();
  if (!mimeType) throw new Error('This browser cannot record WebM video. Try a recent Chrome, Edge or Firefox.');
  if (typeof options.canvas.captureStream !== 'function') {
    throw new Error('This browser cannot record the picture (no canvas.captureStream). Try a recent Chrome, Edge or Firefox.');
  }
  if (options.signal?.aborted) throw new DOMException('The recording was cancelled.', 'AbortError');
  const start = Math.max(0, Math.min(options.startSeconds, options.audio.duration));
  const length = Math.max(0, Math.min(options.durationSeconds, options.audio.duration - start));
  if (length <= 0) throw new Error('There is nothing left to record from here: move the playhead back and try again.');

  const context = new AudioContext({ sampleRate: options.audio.sampleRate });
  const destination = context.createMediaStreamDestination();
  const source = context.createBufferSource();
  source.buffer = options.audio;
  source.connect(destination);
  if (options.audible) source.connect(context.destination);
  const stream = options.canvas.captureStream(options.frameRate ?? 30);
  for (const track of destination.stream.getAudioTracks()) stream.addTrack(track);
  const recorder = new MediaRecorder(stream, { mimeType, videoBitsPerSecond: 5_000_000 });
  const chunks: Blob[] = [];
  recorder.addEventListener('dataavailable', (event) => {
    if (event.data.size > 0) chunks.push(event.data);
  });

  let frameRequest = 0;
  let startedAt = 0;
  const stopped = new Promise<void>((resolve) => recorder.addEventListener('stop', () => resolve(), { once: true }));
  const finish = (): void => {
    cancelAnimationFrame(frameRequest);
    if (recorder.state !== 'inactive') recorder.stop();
    try { source.stop(); } catch { /* already stopped */ }
  };
  const onAbort = (): void => finish();
  options.signal?.addEventListener('abort', onAbort, { once: true });
  const drawFrame = (): void => {
    const elapsed = context.currentTime - startedAt;
    if (elapsed >= length) {
      options.renderAt(start + length);
      options.onProgress?.(1);
      finish();
      return;
    }
    options.renderAt(start + Math.max(0, elapsed));
    options.onProgress?.(Math.max(0, elapsed) / length);
    frameRequest = requestAnimationFrame(drawFrame);
  };

  try {
    await context.resume();
    options.renderAt(start);
    recorder.start(1000);
    startedAt = context.currentTime + 0.05;
    source.start(startedAt, start, length);
    frameRequest = requestAnimationFrame(drawFrame);
    await stopped;
  } finally {
    options.signal?.removeEventListener('abort', onAbort);
    for (const track of stream.getTracks()) track.stop();
    source.disconnect();
    await context.close();
  }
  if (options.signal?.aborted) throw new DOMException('The recording was cancelled.', 'AbortError');
  return new Blob(chunks, { type: mimeType.split(';')[0] });
}
