// The bad-input corpus: files a user (or a host page) can throw at the app, generated
// by the tests (nothing binary is committed). Each entry says what the app must do with
// it: refuse it with a typed error whose message matches, or analyse it (maybe with a
// warning). Node tests write the entries to a temporary folder; browser tests drop them
// onto the app page.
import { closeSync, openSync, writeSync } from 'node:fs';
import { encodeMp3, encodeOggVorbis, encodeWav, longSong, projectSong, renderSong } from '../../scripts/songs/index.ts';

/** Rejects if `promise` has not settled within `ms`: a hang fails the test, it does not stall it. */
export function within<T>(promise: Promise<T>, ms: number, what: string): Promise<T> {
  let timer: ReturnType<typeof setTimeout> | undefined;
  const deadline = new Promise<never>((_, reject) => {
    timer = setTimeout(() => reject(new Error(`${what} did not finish within ${ms} ms`)), ms);
  });
  return Promise.race([promise, deadline]).finally(() => clearTimeout(timer));
}

/** What the app must do with an input: a refusal (error code + message) or an analysis. */
export type BadInputOutcome =
  | { readonly kind: 'refused'; readonly code: string; readonly message: RegExp }
  | { readonly kind: 'analysed'; readonly warning?: RegExp };

export interface BadAudioInput {
  /** The file name the user's file has (its extension is what the user claims it is). */
  readonly name: string;
  readonly bytes: Uint8Array;
  readonly outcome: BadInputOutcome;
  /** Why it is in the corpus. */
  readonly about: string;
}

const NOT_AUDIO = /is not an audio file this app can read\. Choose an mp3, ogg \(Vorbis\), wav or flac file\./;
const CORRUPT = /looks like audio but could not be decoded \(truncated or damaged\)\. Try another copy/;

/** Deterministic bytes (an LCG), never starting with 0xFF (which would look like MPEG sync). */
export function noiseBytes(length: number, seed = 1): Uint8Array {
  const out = new Uint8Array(length);
  let state = seed >>> 0;
  for (let i = 0; i < length; i++) {
    state = (Math.imul(state, 1103515245) + 12345) >>> 0;
    out[i] = state >>> 24;
  }
  if (length > 0 && out[0] === 0xff) out[0] = 0x00;
  return out;
}

function tone(durationSeconds: number, sampleRateHz: number, sample: (t: number) => number): Float32Array {
  const out = new Float32Array(Math.round(durationSeconds * sampleRateHz));
  for (let i = 0; i < out.length; i++) out[i] = sample(i / sampleRateHz);
  return out;
}

/** A float32 WAV (the writer clips pcm16; float32 keeps the extreme values as they are). */
function floatWav(channels: Float32Array[], sampleRateHz: number): Uint8Array {
  return encodeWav(channels, sampleRateHz, { format: 'float32' });
}

/**
 * The audio corpus. `songSeconds` sets the length of the "real music" entries (10 s by
 * default: long enough for one dance window, short enough for a 2-core machine).
 */
export async function badAudioInputs(songSeconds = 10): Promise<BadAudioInput[]> {
  const song = renderSong({ ...projectSong('groove-120'), durationSeconds: songSeconds });
  const mp3 = await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 128 });
  const ogg = await encodeOggVorbis(song.channels, song.sampleRateHz);
  const rate = 44100;
  const text = new TextEncoder().encode('This is a text file, not a song.\n'.repeat(200));
  const png = new Uint8Array([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, ...noiseBytes(4000, 9)]);
  const inputs: BadAudioInput[] = [
    { name: 'notes.mp3', bytes: text, outcome: { kind: 'refused', code: 'not-audio', message: NOT_AUDIO }, about: 'text under an .mp3 name' },
    { name: 'noise.ogg', bytes: noiseBytes(8000, 2), outcome: { kind: 'refused', code: 'not-audio', message: NOT_AUDIO }, about: 'random bytes under an .ogg name' },
    { name: 'picture.wav', bytes: png, outcome: { kind: 'refused', code: 'not-audio', message: NOT_AUDIO }, about: 'a PNG under a .wav name' },
    { name: 'noise.flac', bytes: noiseBytes(8000, 3), outcome: { kind: 'refused', code: 'not-audio', message: NOT_AUDIO }, about: 'random bytes under a .flac name' },
    { name: 'empty.mp3', bytes: new Uint8Array(0), outcome: { kind: 'refused', code: 'empty-file', message: /is empty \(0 bytes\)\. Choose an audio file/ }, about: 'zero bytes' },
    { name: 'cut-in-header.mp3', bytes: mp3.slice(0, 300), outcome: { kind: 'refused', code: 'corrupt', message: CORRUPT }, about: 'an mp3 truncated to 300 bytes' },
    { name: 'cut-in-header.ogg', bytes: ogg.slice(0, 100), outcome: { kind: 'refused', code: 'corrupt', message: CORRUPT }, about: 'an ogg truncated inside its headers' },
    { name: 'cut-in-half.mp3', bytes: mp3.slice(0, mp3.length >> 1), outcome: { kind: 'analysed' }, about: 'an mp3 truncated halfway: the part present is analysed' },
    { name: 'cut-in-half.ogg', bytes: ogg.slice(0, ogg.length >> 1), outcome: { kind: 'analysed' }, about: 'an ogg truncated halfway: the part present is analysed' },
    { name: 'garbage-body.mp3', bytes: new Uint8Array([...mp3.subarray(0, 600), ...noiseBytes(mp3.length - 600, 4)]), outcome: { kind: 'refused', code: 'corrupt', message: CORRUPT }, about: 'an mp3 header followed by garbage' },
    {
      name: 'silence.wav',
      bytes: encodeWav([new Float32Array(rate * songSeconds)], rate),
      outcome: { kind: 'analysed', warning: /silent \(peak below −80 dBFS\)/ },
      about: 'digital silence',
    },
    { name: 'dc-offset.wav', bytes: encodeWav([tone(songSeconds, rate, () => 0.5)], rate), outcome: { kind: 'analysed' }, about: 'a constant +0.5 (DC offset, nothing else)' },
    {
      name: 'square-full-scale.wav',
      bytes: encodeWav([tone(songSeconds, rate, (t) => (Math.floor(t * 220) % 2 === 0 ? 1 : -1))], rate),
      outcome: { kind: 'analysed' },
      about: 'a full-scale 110 Hz square wave',
    },
    {
      name: 'extreme-float.wav',
      // Finite float32 samples far outside [−1, 1] (3e38, the float32 range's edge) and denormals.
      bytes: floatWav([tone(songSeconds, rate, (t) => (Math.floor(t * 200) % 2 === 0 ? 3e38 : -1e-42))], rate),
      outcome: { kind: 'analysed' },
      about: 'NaN-free but extreme PCM: ±3e38 and denormals in a float WAV',
    },
    {
      name: 'song-mono-8k.wav',
      bytes: encodeWav(renderSong({ ...projectSong('groove-120'), durationSeconds: songSeconds, sampleRateHz: 8000, channelCount: 1 }).channels, 8000),
      outcome: { kind: 'analysed' },
      about: '8 kHz mono',
    },
    { name: 'song-6ch-192k.wav', bytes: sixChannel192k(songSeconds), outcome: { kind: 'analysed' }, about: '192 kHz, 6 channels' },
  ];
  return inputs;
}

function sixChannel192k(seconds: number): Uint8Array {
  const song = renderSong({ ...projectSong('groove-120'), durationSeconds: seconds, sampleRateHz: 192000, channelCount: 2 });
  return encodeWav([0, 1, 2, 3, 4, 5].map((c) => song.channels[c % 2]), 192000);
}

/** The 60-minute entries: refused as too long, before memory grows with them. */
export const TOO_LONG = /songs up to 30 minutes are accepted\. Trim it or choose a shorter song\./;

/**
 * Writes a 60-minute mono 8 kHz PCM16 WAV (57.6 MB) to `file`: the header, then one
 * second of a 120 BPM click repeated, so it costs no synthesis and little memory.
 */
export function writeHourLongWav(file: string, minutes = 60): void {
  const rate = 8000;
  const second = tone(1, rate, (t) => ((t * 2) % 1 < 0.01 ? 0.8 : 0));
  const block = encodeWav([second], rate);
  const body = block.subarray(44); // the canonical 44-byte header for 1 ch, pcm16
  const header = encodeWav([new Float32Array(0)], rate).slice(0, 44);
  const view = new DataView(header.buffer);
  const dataBytes = body.length * minutes * 60;
  view.setUint32(4, 36 + dataBytes, true);
  view.setUint32(40, dataBytes, true);
  const fd = openSync(file, 'w');
  try {
    writeSync(fd, header);
    for (let s = 0; s < minutes * 60; s++) writeSync(fd, body);
  } finally {
    closeSync(fd);
  }
}

/**
 * A 60-minute 32 kb/s mono MP3 (≈ 14 MB): a 20 s encoded song repeated back to back. MPEG
 * frames are self-delimiting, so decoders play the concatenation as one long stream.
 */
export async function hourLongMp3(minutes = 60): Promise<Uint8Array> {
  const song = renderSong({ ...longSong(20, { sampleRateHz: 16000, channelCount: 1 }) });
  const piece = await encodeMp3(song.channels, 16000, { bitrateKbps: 32 });
  const repeats = Math.ceil((minutes * 60) / 20);
  const out = new Uint8Array(piece.length * repeats);
  for (let r = 0; r < repeats; r++) out.set(piece, r * piece.length);
  return out;
}

/** Malformed character files, with the message each must get (CharacterLoadError / MissingBonesError). */
export interface BadCharacterInput {
  readonly name: string;
  readonly bytes: Uint8Array;
  readonly message: RegExp;
  readonly about: string;
}

function glb(json: unknown, bin?: Uint8Array): Uint8Array {
  const jsonBytes = new TextEncoder().encode(JSON.stringify(json));
  const jsonPadded = new Uint8Array(Math.ceil(jsonBytes.length / 4) * 4).fill(0x20);
  jsonPadded.set(jsonBytes);
  const binPadded = bin ? new Uint8Array(Math.ceil(bin.length / 4) * 4) : null;
  if (bin && binPadded) binPadded.set(bin);
  const total = 12 + 8 + jsonPadded.length + (binPadded ? 8 + binPadded.length : 0);
  const out = new Uint8Array(total);
  const view = new DataView(out.buffer);
  view.setUint32(0, 0x46546c67, true);
  view.setUint32(4, 2, true);
  view.setUint32(8, total, true);
  view.setUint32(12, jsonPadded.length, true);
  view.setUint32(16, 0x4e4f534a, true); // JSON
  out.set(jsonPadded, 20);
  if (binPadded) {
    const at = 20 + jsonPadded.length;
    view.setUint32(at, binPadded.length, true);
    view.setUint32(at + 4, 0x004e4942, true); // BIN
    out.set(binPadded, at + 8);
  }
  return out;
}

const encodeText = (text: string): Uint8Array => new TextEncoder().encode(text);

export function badCharacterInputs(): BadCharacterInput[] {
  const emptyScene = { asset: { version: '2.0' }, scenes: [{ nodes: [0] }], scene: 0, nodes: [{ name: 'Empty' }] };
  const valid = glb(emptyScene);
  return [
    { name: 'empty.glb', bytes: new Uint8Array(0), message: /is empty or truncated \(0 bytes\)/, about: 'zero bytes' },
    { name: 'noise.glb', bytes: noiseBytes(4096, 5), message: /is not a binary glTF \(no "glTF" header\)/, about: 'random bytes under a .glb name' },
    { name: 'noise.vrm', bytes: noiseBytes(4096, 6), message: /is not a binary glTF \(no "glTF" header\)/, about: 'random bytes under a .vrm name' },
    { name: 'cut.glb', bytes: valid.slice(0, 30), message: /Could not read "cut\.glb" as glTF: .*export it again from your 3D tool/, about: 'a GLB cut inside its JSON chunk' },
    { name: 'broken.gltf', bytes: encodeText('{"asset": {"version": "2.0"}, "nodes": [ {'), message: /is not valid glTF JSON/, about: 'a .gltf whose JSON is cut' },
    { name: 'array.gltf', bytes: encodeText(`[${' 1,'.repeat(20)} 2]`), message: /Could not read "array\.gltf" as glTF: .*Unsupported asset/, about: 'JSON that is not a glTF object' },
    {
      name: 'external.gltf',
      bytes: encodeText(JSON.stringify({ ...emptyScene, buffers: [{ uri: 'https://third-party.example/body.bin', byteLength: 4 }] })),
      message: /refers to separate files \(https:\/\/third-party\.example\/body\.bin\)/,
      about: 'a .gltf that points at a third-party URL (must not be fetched)',
    },
    { name: 'no-rig.glb', bytes: valid, message: /bone|rig|humanoid/i, about: 'a valid GLB with no skeleton' },
    {
      name: 'bad-vrm.vrm',
      bytes: glb({ ...emptyScene, extensionsUsed: ['VRMC_vrm'], extensions: { VRMC_vrm: { specVersion: '1.0', humanoid: { humanBones: { hips: { node: 99 } } }, meta: { name: 'x', authors: ['tests'], licenseUrl: 'https://vrm.dev/licenses/1.0/' } } } }),
      message: /Could not read "bad-vrm\.vrm" as glTF: .*export it again from your 3D tool/,
      about: 'a VRM whose humanoid points at a node that does not exist',
    },
    {
      name: 'huge-chunk.glb',
      bytes: (() => {
        const bytes = valid.slice();
        new DataView(bytes.buffer).setUint32(12, 0x7ffffff0, true); // JSON chunk claims 2 GB
        return bytes;
      })(),
      message: /Could not read "huge-chunk\.glb" as glTF: .*export it again/,
      about: 'a GLB whose chunk length runs past the file',
    },
  ];
}
