// Renders a song description into sample channels plus its exact beat ground truth.

import {
  midiToHz,
  renderHat,
  renderKick,
  renderPluck,
  renderSnare,
  renderSynthVoice,
  voiceLengthSeconds,
  type VoiceTiming,
} from './instruments.ts';
import { mulberry32 } from './prng.ts';
import { composeScore, type Instrument, type Key, type Note, type SongStyle } from './score.ts';
import { beatGrid, type ResolvedTempoSegment, type TempoSegment } from './tempo-map.ts';

export interface SongDescription {
  name: string;
  /** Default 44100. */
  sampleRateHz?: number;
  /** 1 (mono) or 2 (stereo, the default). */
  channelCount?: 1 | 2;
  durationSeconds: number;
  tempo: TempoSegment[];
  style: SongStyle;
  key: Key;
  /** Scale degrees 1..7, one chord per bar, cycled. */
  progression: number[];
  seed: number;
}

export interface RenderOptions {
  /** Also return each instrument group on its own, mono, scaled like the mix. */
  stems?: boolean;
}

export type StemName = 'drums' | 'kick' | 'bass' | 'chords' | 'arp';

export interface RenderedSong {
  name: string;
  sampleRateHz: number;
  durationSeconds: number;
  /** channelCount × (round(durationSeconds · sampleRateHz),) samples, peak at −1 dBFS. */
  channels: Float32Array[];
  bpmSegments: ResolvedTempoSegment[];
  /** (B,) every beat, seconds, exact (doubles). */
  beatTimesSeconds: Float64Array;
  /** (B,) 0 = downbeat. */
  beatInBar: Int32Array;
  downbeatTimesSeconds: Float64Array;
  notes: Note[];
  stems?: Record<StemName, Float32Array>;
}

const SAMPLE_RATE_MIN_HZ = 8000;
const SAMPLE_RATE_MAX_HZ = 192000;
const PEAK = 0.89; // −1 dBFS: headroom for lossy encoders' overshoot
const FADE_OUT_SECONDS = 0.75;

/** Mix level and stereo position (−1 left … +1 right) of each instrument. */
const MIX: Record<Instrument, { gain: number; pan: number }> = {
  kick: { gain: 0.75, pan: 0 },
  snare: { gain: 0.42, pan: -0.05 },
  hat: { gain: 0.2, pan: 0.3 },
  openHat: { gain: 0.13, pan: 0.3 },
  bass: { gain: 0.45, pan: 0 },
  chord: { gain: 0.17, pan: 0 },
  arp: { gain: 0.24, pan: -0.3 },
};

function stemOf(instrument: Instrument): StemName {
  if (instrument === 'kick') return 'kick';
  if (instrument === 'snare' || instrument === 'hat' || instrument === 'openHat') return 'drums';
  if (instrument === 'bass') return 'bass';
  return instrument === 'chord' ? 'chords' : 'arp';
}

function checkDescription(d: SongDescription): { sampleRateHz: number; channelCount: 1 | 2 } {
  const sampleRateHz = d.sampleRateHz ?? 44100;
  const channelCount = d.channelCount ?? 2;
  if (!Number.isInteger(sampleRateHz) || sampleRateHz < SAMPLE_RATE_MIN_HZ || sampleRateHz > SAMPLE_RATE_MAX_HZ) {
    throw new Error(`song "${d.name}": sampleRateHz must be an integer ${SAMPLE_RATE_MIN_HZ}..${SAMPLE_RATE_MAX_HZ}, got ${sampleRateHz}`);
  }
  if (channelCount !== 1 && channelCount !== 2) {
    throw new Error(`song "${d.name}": channelCount must be 1 or 2, got ${String(channelCount)}`);
  }
  if (!(d.durationSeconds > 0 && d.durationSeconds <= 4 * 3600)) {
    throw new Error(`song "${d.name}": durationSeconds must be in (0, 14400], got ${d.durationSeconds}`);
  }
  return { sampleRateHz, channelCount };
}

/** Renders one note into `scratch`, mono. */
function renderNote(note: Note, scratch: Float32Array, timing: VoiceTiming, channelPhase: number): void {
  const random = mulberry32(note.seed);
  switch (note.instrument) {
    case 'kick':
      return renderKick(scratch, timing, midiToHz(note.midi), note.velocity, random);
    case 'snare':
      return renderSnare(scratch, timing, note.velocity, random);
    case 'hat':
      return renderHat(scratch, timing, note.velocity, 0.03, random);
    case 'openHat':
      return renderHat(scratch, timing, note.velocity, 0.14, random);
    case 'arp':
      return renderPluck(scratch, timing, midiToHz(note.midi), note.velocity);
    case 'bass':
      return renderSynthVoice(scratch, timing, {
        frequencyHz: midiToHz(note.midi),
        durationSeconds: note.durationSeconds,
        velocity: note.velocity,
        attackSeconds: 0.004,
        decaySeconds: 0.12,
        sustainLevel: 0.6,
        cutoffHz: 220,
        cutoffEnvelopeHz: 1400,
        cutoffDecaySeconds: 0.07,
        triangleMix: 0.35,
        startPhase: 0,
      });
    case 'chord': {
      // Two detuned saws, one per side, for width; `channelPhase` picks which one this is.
      const detuneCents = channelPhase < 0.5 ? -7 : 7;
      const isPad = note.durationSeconds > 0.6;
      return renderSynthVoice(scratch, timing, {
        frequencyHz: midiToHz(note.midi + detuneCents / 100),
        durationSeconds: note.durationSeconds,
        velocity: note.velocity,
        attackSeconds: isPad ? 0.09 : 0.008,
        decaySeconds: isPad ? 0.6 : 0.15,
        sustainLevel: isPad ? 0.55 : 0.3,
        cutoffHz: isPad ? 700 : 1200,
        cutoffEnvelopeHz: isPad ? 1500 : 3000,
        cutoffDecaySeconds: isPad ? 0.5 : 0.1,
        triangleMix: 0.15,
        startPhase: (random() + channelPhase) % 1,
      });
    }
  }
}

/** Synthesizes the whole song; deterministic for a given description. */
export function renderSong(description: SongDescription, options: RenderOptions = {}): RenderedSong {
  const { sampleRateHz, channelCount } = checkDescription(description);
  const durationSeconds = description.durationSeconds;
  const grid = beatGrid(description.tempo, durationSeconds);
  const notes = composeScore(grid, {
    style: description.style,
    key: description.key,
    progression: description.progression,
    seed: description.seed,
    durationSeconds,
  });
  const length = Math.round(durationSeconds * sampleRateHz);
  const channels = Array.from({ length: channelCount }, () => new Float32Array(length));
  const stems = options.stems
    ? { drums: new Float32Array(length), kick: new Float32Array(length), bass: new Float32Array(length), chords: new Float32Array(length), arp: new Float32Array(length) }
    : undefined;
  const voices = new VoiceCache(sampleRateHz);
  for (const note of notes) {
    const first = Math.ceil(note.timeSeconds * sampleRateHz);
    const count = Math.min(Math.ceil(voiceLengthSeconds(note.instrument, note.durationSeconds) * sampleRateHz), length - first);
    if (count <= 0) continue;
    const { gain, pan } = MIX[note.instrument];
    // Chords render one detuned voice per side; everything else once, panned equal-power.
    const passes = note.instrument === 'chord' ? [-0.6, 0.6] : [pan];
    for (let p = 0; p < passes.length; p++) {
      const voice = voices.get(note, p / passes.length, first / sampleRateHz - note.timeSeconds, count);
      const angle = ((passes[p] + 1) * Math.PI) / 4;
      const left = Math.cos(angle) * Math.SQRT2 * note.velocity;
      const right = Math.sin(angle) * Math.SQRT2 * note.velocity;
      const monoGain = (gain * (left + right)) / 2;
      if (channelCount === 1) {
        addScaled(channels[0], first, voice, count, monoGain);
      } else {
        const outLeft = channels[0];
        const outRight = channels[1];
        const gainLeft = gain * left;
        const gainRight = gain * right;
        for (let k = 0; k < count; k++) {
          const x = voice[k];
          outLeft[first + k] += gainLeft * x;
          outRight[first + k] += gainRight * x;
        }
      }
      if (stems) addScaled(stems[stemOf(note.instrument)], first, voice, count, monoGain);
    }
  }
  finishMix(channels, stems ? Object.values(stems) : [], sampleRateHz);
  return {
    name: description.name,
    sampleRateHz,
    durationSeconds,
    channels,
    bpmSegments: grid.segments,
    beatTimesSeconds: grid.beatTimesSeconds,
    beatInBar: grid.beatInBar,
    downbeatTimesSeconds: grid.downbeatTimesSeconds,
    notes,
    ...(stems ? { stems } : {}),
  };
}

// Drum onsets keep 1/16-sample timing; a pitched note may start up to a sample early.
const DRUM_OFFSET_STEPS = 16;
const CACHE_LIMIT_SAMPLES = 32 * 1024 * 1024; // 128 MiB of voices at most

/**
 * Renders each distinct voice once, at velocity 1 (every voice is linear in velocity), and
 * hands back the same samples for its repeats, as a sampler plays one recorded hit many
 * times. Drums are keyed by their sub-sample onset offset too, so beats stay exact.
 */
class VoiceCache {
  private readonly voices = new Map<string, Float32Array>();
  private cachedSamples = 0;
  private scratch = new Float32Array(0);

  constructor(private readonly sampleRateHz: number) {}

  get(note: Note, channelPhase: number, offsetSeconds: number, count: number): Float32Array {
    const isDrum = note.instrument === 'kick' || note.instrument === 'snare' || note.instrument === 'hat' || note.instrument === 'openHat';
    const step = isDrum ? Math.min(DRUM_OFFSET_STEPS - 1, Math.floor(offsetSeconds * this.sampleRateHz * DRUM_OFFSET_STEPS)) : 0;
    const key = `${note.instrument}|${note.midi}|${note.durationSeconds}|${channelPhase}|${step}|${count}`;
    const found = this.voices.get(key);
    if (found) return found;
    const full = this.cachedSamples + count <= CACHE_LIMIT_SAMPLES;
    if (!full && this.scratch.length < count) this.scratch = new Float32Array(count);
    const out = full ? new Float32Array(count) : this.scratch;
    const timing: VoiceTiming = {
      offsetSeconds: isDrum ? (step + 0.5) / (DRUM_OFFSET_STEPS * this.sampleRateHz) : 0,
      sampleRateHz: this.sampleRateHz,
      count,
    };
    renderNote({ ...note, velocity: 1 }, out, timing, channelPhase);
    if (full) {
      this.voices.set(key, out);
      this.cachedSamples += count;
    }
    return out;
  }
}

function addScaled(out: Float32Array, first: number, source: Float32Array, count: number, gain: number): void {
  for (let k = 0; k < count; k++) out[first + k] += gain * source[k];
}

/** Fades the last 0.75 s out and scales the mix (and stems alike) to a −1 dBFS peak. */
function finishMix(channels: Float32Array[], stems: Float32Array[], sampleRateHz: number): void {
  const length = channels[0].length;
  const fadeLength = Math.min(length, Math.round(FADE_OUT_SECONDS * sampleRateHz));
  let peak = 0;
  for (const channel of channels) {
    for (let k = 0; k < fadeLength; k++) channel[length - fadeLength + k] *= 1 - k / fadeLength;
    for (let k = 0; k < length; k++) {
      const a = Math.abs(channel[k]);
      if (a > peak) peak = a;
    }
  }
  if (peak === 0) return;
  const scale = PEAK / peak;
  for (const buffer of [...channels, ...stems]) for (let k = 0; k < length; k++) buffer[k] *= scale;
}
