// The bad-input corpus: files a user (or a host page) can throw at the app, generated
// by the tests (nothing binary is committed). Each entry says what the app must do with
// it: refuse it with a typed error whose message matches, or analyse it (maybe with a
// warning). Node tests write the entries to a temporary folder; browser tests drop them
// onto the app page.
import { closeSync, openSync, writeSync } from 'node:fs';
import { encodeFlac, encodeMp3, encodeOggVorbis, encodeWav, longSong, projectSong, renderSong } from '../../scripts/songs/index.ts';

/** Rejects if `promise` has not settled within `ms`: a hang fails the test, it does not stall it. */
export function within<T>(promise: Promise<T>, ms: number, what: string): Promise<T> {
  let timer: ReturnType<typeof setTimeout> | undefined;
  const deadline = new Promise<never>((_, reject) => {
    timer = setTimeout(() => reject(new Error(`${what} did not finish within ${ms} ms`)), ms);
  });
  return Promise.race([promise, deadline]).finally(() => clearTimeout(timer));
}

/**
 * What the app must do with an input: a refusal (error code + message), an analysis, or,
 * for a damaged file, either one: a refusal saying so, or an analysis that warns of the
 * damage and still finds the song's tempo (the decoders differ in what they recover).
 */
export type BadInputOutcome =
  | { readonly kind: 'refused'; readonly code: string; readonly message: RegExp }
  | { readonly kind: 'analysed'; readonly warning?: RegExp }
  | { readonly kind: 'refused-or-analysed'; readonly code: string; readonly message: RegExp; readonly warning: RegExp; readonly tempoBpm: number };

export interface BadAudioInput {
  /** The file name the user's file has (its extension is what the user claims it is). */
  readonly name: string;
  readonly bytes: Uint8Array;
  readonly outcome: BadInputOutcome;
  /** Why it is in the corpus. */
  readonly about: string;
}

const NOT_AUDIO = /is not an audio file this app can read\. Choose an mp3, ogg \(Vorbis\), wav or flac file\./;
const CORRUPT = /looks like audio but (most of it )?could not be decoded .*Try another copy/;
/** The refusal of a file most of which is not the audio its header announces. */
export const DAMAGED = /looks like audio but most of it could not be decoded \(.+\)\. Try another copy of the file, or re-export it\./;
const PARTLY_DAMAGED = /is partly damaged: .* could not be decoded and was skipped|decoder had trouble|is truncated/;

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

/** `bytes` with the share `from`..`to` of its length overwritten by noise (a damaged middle). */
export function damagedMiddle(bytes: Uint8Array, from: number, to: number, seed = 7): Uint8Array {
  const out = bytes.slice();
  const start = Math.floor(bytes.length * from);
  out.set(noiseBytes(Math.floor(bytes.length * to) - start, seed), start);
  return out;
}

/** Where the first audio page starts: after the identification, comment and setup headers. */
function oggHeaderEnd(ogg: Uint8Array): number {
  let pages = 0;
  for (let i = 0; i + 4 <= ogg.length; i++) {
    if (ogg[i] === 0x4f && ogg[i + 1] === 0x67 && ogg[i + 2] === 0x67 && ogg[i + 3] === 0x53 && ++pages === 3) return i;
  }
  throw new Error('an Ogg Vorbis file with fewer than three pages');
}

/** Where a FLAC file's first frame starts: after "fLaC" and its metadata blocks. */
function flacHeaderEnd(flac: Uint8Array): number {
  let at = 4;
  for (;;) {
    const last = flac[at] & 0x80;
    at += 4 + ((flac[at + 1] << 16) | (flac[at + 2] << 8) | flac[at + 3]);
    if (last) return at;
  }
}

/** The 4-byte header of an MPEG-1 Layer III frame (128 kbit/s, 44.1 kHz, joint stereo). */
export const MPEG_FRAME_HEADER = Object.freeze([0xff, 0xfb, 0x90, 0x64]);

/** Noise of `length` bytes behind the first bytes of a real file: a header that promises audio. */
export function headerThenNoise(header: Uint8Array, length: number, seed: number): Uint8Array {
  const out = noiseBytes(length, seed);
  out.set(header);
  return out;
}

/** An MP4 "ftyp" box (M4A): what an .m4a starts with. */
export const MP4_FTYP = new Uint8Array([0, 0, 0, 0x18, 0x66, 0x74, 0x79, 0x70, 0x4d, 0x34, 0x41, 0x20, 0, 0, 0, 0, 0x4d, 0x34, 0x41, 0x20, 0x69, 0x73, 0x6f, 0x6d]);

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
  // Mono at 22.05 kHz: our FLAC writer stores samples verbatim, and a page gets the file whole.
  const flac = encodeFlac(renderSong({ ...projectSong('groove-120'), durationSeconds: songSeconds, sampleRateHz: 22050, channelCount: 1 }).channels, 22050);
  const rate = 44100;
  const refusedDamaged = { kind: 'refused', code: 'corrupt', message: DAMAGED } as const;
  const eitherDamaged = { kind: 'refused-or-analysed', code: 'corrupt', message: DAMAGED, warning: PARTLY_DAMAGED, tempoBpm: 120 } as const;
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
    // Random bytes under each audio name, bare or behind the header of a real file of that kind.
    { name: 'noise.mp3', bytes: noiseBytes(200_000, 10), outcome: { kind: 'refused', code: 'not-audio', message: NOT_AUDIO }, about: 'random bytes under an .mp3 name' },
    { name: 'noise.wav', bytes: noiseBytes(8000, 11), outcome: { kind: 'refused', code: 'not-audio', message: NOT_AUDIO }, about: 'random bytes under a .wav name' },
    { name: 'noise.m4a', bytes: noiseBytes(8000, 12), outcome: { kind: 'refused', code: 'not-audio', message: NOT_AUDIO }, about: 'random bytes under an .m4a name' },
    { name: 'sync-noise.mp3', bytes: headerThenNoise(new Uint8Array(MPEG_FRAME_HEADER), 200_000, 13), outcome: refusedDamaged, about: 'an MPEG frame header, then 200 kB of random bytes (mpg123 would "decode" 2–4 s of noise out of it)' },
    { name: 'id3-noise.mp3', bytes: headerThenNoise(new Uint8Array([0x49, 0x44, 0x33, 3, 0, 0, 0, 0, 0, 10, ...new Uint8Array(10)]), 200_000, 14), outcome: refusedDamaged, about: 'an empty ID3v2 tag, then random bytes' },
    { name: 'garbage-body.ogg', bytes: headerThenNoise(ogg.subarray(0, oggHeaderEnd(ogg)), ogg.length, 15), outcome: { kind: 'refused', code: 'corrupt', message: CORRUPT }, about: 'an ogg\'s three header pages, then random bytes' },
    { name: 'garbage-body.flac', bytes: headerThenNoise(flac.subarray(0, flacHeaderEnd(flac)), 200_000, 16), outcome: { kind: 'refused', code: 'corrupt', message: CORRUPT }, about: 'a FLAC header (STREAMINFO), then random bytes' },
    { name: 'garbage-body.m4a', bytes: headerThenNoise(MP4_FTYP, 50_000, 17), outcome: { kind: 'refused', code: 'corrupt', message: CORRUPT }, about: 'an MP4 "ftyp" box, then random bytes' },
    // Real songs with damaged middles: mostly intact is analysed (or refused, plainly); mostly noise is refused.
    { name: 'damaged-fifth.mp3', bytes: damagedMiddle(mp3, 0.4, 0.6), outcome: eitherDamaged, about: 'an mp3 with its middle fifth overwritten by noise' },
    { name: 'damaged-fifth.ogg', bytes: damagedMiddle(ogg, 0.4, 0.6), outcome: eitherDamaged, about: 'an ogg with its middle fifth overwritten by noise' },
    { name: 'damaged-fifth.flac', bytes: damagedMiddle(flac, 0.4, 0.6), outcome: eitherDamaged, about: 'a FLAC with its middle fifth overwritten by noise' },
    { name: 'damaged-most.mp3', bytes: damagedMiddle(mp3, 0.15, 0.9), outcome: refusedDamaged, about: 'an mp3 with three quarters overwritten by noise' },
    { name: 'damaged-most.ogg', bytes: damagedMiddle(ogg, 0.15, 0.9), outcome: refusedDamaged, about: 'an ogg with three quarters overwritten by noise' },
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
