// Typed errors for everything that can be wrong with a user's audio. Each carries a
// stable `code` for programs and a `userMessage` that says what happened and what to do.

export type AudioErrorCode =
  | 'empty-file'
  | 'not-audio'
  | 'corrupt'
  | 'file-too-large'
  | 'too-short'
  | 'too-long'
  | 'sample-rate'
  | 'channels'
  | 'aborted';

export class AudioAnalysisError extends Error {
  readonly code: AudioErrorCode;
  /** One or two sentences for a person: what is wrong and what to do about it. */
  readonly userMessage: string;

  constructor(code: AudioErrorCode, userMessage: string, options?: { cause?: unknown }) {
    super(userMessage, options);
    this.name = 'AudioAnalysisError';
    this.code = code;
    this.userMessage = userMessage;
  }
}

export function isAudioAnalysisError(value: unknown): value is AudioAnalysisError {
  return value instanceof AudioAnalysisError;
}

/** Limits the analysis accepts; outside them it fails with a clear message, never hangs. */
export const AUDIO_LIMITS = Object.freeze({
  minSampleRateHz: 8000,
  maxSampleRateHz: 192000,
  maxChannels: 8,
  /** Shorter than this there is not one spectral frame's worth of music. */
  minDurationSeconds: 1,
  /** The generation window; shorter songs are analysed but flagged. */
  windowSeconds: 7,
  maxDurationSeconds: 30 * 60,
  /** Encoded bytes read before decoding: bounds memory for files that would decode past 30 min. */
  maxFileBytes: 512 * 1024 * 1024,
});

export function formatSeconds(seconds: number): string {
  if (seconds < 60) return `${seconds.toFixed(1)} s`;
  const minutes = Math.floor(seconds / 60);
  return `${minutes} min ${Math.round(seconds - minutes * 60)} s`;
}

export function emptyFileError(name: string): AudioAnalysisError {
  return new AudioAnalysisError('empty-file', `"${name}" is empty (0 bytes). Choose an audio file (mp3, ogg, wav or flac).`);
}

export function notAudioError(name: string): AudioAnalysisError {
  return new AudioAnalysisError(
    'not-audio',
    `"${name}" is not an audio file this app can read. Choose an mp3, ogg (Vorbis), wav or flac file.`,
  );
}

export function corruptError(name: string, cause?: unknown): AudioAnalysisError {
  return new AudioAnalysisError(
    'corrupt',
    `"${name}" looks like audio but could not be decoded (truncated or damaged). Try another copy of the file, or re-export it.`,
    { cause },
  );
}

/** Most of the file is not the audio its header announces (damaged, or not audio at all). */
export function damagedError(name: string, detail: string, cause?: unknown): AudioAnalysisError {
  return new AudioAnalysisError(
    'corrupt',
    `"${name}" looks like audio but most of it could not be decoded (${detail}). Try another copy of the file, or re-export it.`,
    { cause },
  );
}

export function fileTooLargeError(name: string, bytes: number): AudioAnalysisError {
  const mb = Math.round(bytes / (1024 * 1024));
  const limit = Math.round(AUDIO_LIMITS.maxFileBytes / (1024 * 1024));
  return new AudioAnalysisError('file-too-large', `"${name}" is ${mb} MB; files up to ${limit} MB are accepted. Use a compressed (mp3/ogg) or shorter file.`);
}

export function tooShortError(durationSeconds: number): AudioAnalysisError {
  return new AudioAnalysisError(
    'too-short',
    `The audio is ${formatSeconds(durationSeconds)} long; at least ${AUDIO_LIMITS.minDurationSeconds} s is needed (7 s or more for a full dance). Choose a longer song.`,
  );
}

export function tooLongError(durationSeconds: number | null): AudioAnalysisError {
  const what = durationSeconds === null ? 'longer than 30 minutes' : `${formatSeconds(durationSeconds)} long`;
  return new AudioAnalysisError('too-long', `The audio is ${what}; songs up to 30 minutes are accepted. Trim it or choose a shorter song.`);
}

export function sampleRateError(sampleRateHz: number): AudioAnalysisError {
  return new AudioAnalysisError(
    'sample-rate',
    `The audio's sample rate is ${sampleRateHz} Hz; rates from ${AUDIO_LIMITS.minSampleRateHz} to ${AUDIO_LIMITS.maxSampleRateHz} Hz are supported. Re-export it at 44100 or 48000 Hz.`,
  );
}

export function channelsError(channelCount: number): AudioAnalysisError {
  return new AudioAnalysisError(
    'channels',
    `The audio has ${channelCount} channels; 1 to ${AUDIO_LIMITS.maxChannels} are supported. Re-export it as stereo.`,
  );
}

export function abortedError(): AudioAnalysisError {
  return new AudioAnalysisError('aborted', 'The analysis was cancelled.');
}
