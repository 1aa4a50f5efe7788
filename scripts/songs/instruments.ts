// The synthesizer's voices. Each renders one note, mono, into the start of `out`:
// sample k sounds at τ = offsetSeconds + k / sampleRateHz seconds after the note's exact
// onset, so a note starts between samples when its time does (beat times stay exact).
// Exponential envelopes run as per-sample multiplications (no exp() per sample) to keep
// a 60-minute render quick.

export interface VoiceTiming {
  /** τ of out[0]: how far the first rendered sample lies after the note's onset, seconds (0 ≤ offset < 1/sr). */
  offsetSeconds: number;
  sampleRateHz: number;
  /** Samples to render into out[0..count). */
  count: number;
}

const TWO_PI = 2 * Math.PI;

// Math.sin costs ~10 ns here; a 4096-point table with linear interpolation is within 3e-7.
const SINE_TABLE_SIZE = 4096;
const SINE_TABLE = new Float64Array(SINE_TABLE_SIZE + 1);
for (let i = 0; i <= SINE_TABLE_SIZE; i++) SINE_TABLE[i] = Math.sin((TWO_PI * i) / SINE_TABLE_SIZE);

// Noise inside the per-sample loops is an inlined xorshift32 (a closure call per sample
// doubled the drums' cost); its seed comes from the note's own generator.
const NOISE_SCALE = 1 / 2147483648; // int32 state → [−1, 1)

function noiseSeed(random: () => number): number {
  return (Math.floor(random() * 4294967295) | 1) | 0;
}

/** sin(2π·phase), phase in [0, 1). */
function sineOfPhase(phase: number): number {
  const position = phase * SINE_TABLE_SIZE;
  const index = position | 0;
  const a = SINE_TABLE[index];
  return a + (position - index) * (SINE_TABLE[index + 1] - a);
}

/** Equal-tempered frequency of a MIDI note, Hz. */
export function midiToHz(midi: number): number {
  return 440 * Math.pow(2, (midi - 69) / 12);
}

/** Length a voice needs for a note of `durationSeconds` (its tail included), seconds. */
export function voiceLengthSeconds(instrument: string, durationSeconds: number): number {
  switch (instrument) {
    case 'kick':
      return 0.5;
    case 'snare':
      return 0.35;
    case 'hat':
      return 0.12;
    case 'openHat':
      return 0.45;
    case 'arp':
      return Math.max(durationSeconds, 0.05) + 0.6;
    default:
      return durationSeconds + RELEASE_SECONDS;
  }
}

const RELEASE_SECONDS = 0.15;

/**
 * Kick: a sine whose pitch falls from 3.2× to 1× its tuning in ~20 ms, with a 3 ms noise
 * click on top. Tuned to the song's key (as producers do) so it adds no foreign chroma.
 */
export function renderKick(
  out: Float32Array,
  t: VoiceTiming,
  tuningHz: number,
  velocity: number,
  random: () => number,
): void {
  const sweepHz = 2.2 * tuningHz;
  const { offsetSeconds, sampleRateHz: sr, count } = t;
  const dt = 1 / sr;
  const sweepTau = 0.02;
  const ampTau = 0.16;
  let sweep = Math.exp(-offsetSeconds / sweepTau);
  const sweepStep = Math.exp(-dt / sweepTau);
  let amp = velocity * Math.exp(-offsetSeconds / ampTau);
  const ampStep = Math.exp(-dt / ampTau);
  let click = velocity * 0.35 * Math.exp(-offsetSeconds / 0.003);
  const clickStep = Math.exp(-dt / 0.003);
  // Phase of f(τ) = tuning + sweep·e^(−τ/20ms) in cycles: closed form at the first sample
  // (exact from the onset on), then accumulated.
  let phase = tuningHz * offsetSeconds + sweepHz * sweepTau * (1 - sweep);
  phase -= Math.floor(phase);
  for (let k = 0; k < count; k++) {
    out[k] = amp * sineOfPhase(phase);
    phase += (tuningHz + sweepHz * sweep) * dt;
    if (phase >= 1) phase -= 1;
    sweep *= sweepStep;
    amp *= ampStep;
  }
  const clickCount = Math.min(count, Math.ceil(0.03 * sr));
  let state = noiseSeed(random);
  for (let k = 0; k < clickCount; k++) {
    state ^= state << 13;
    state ^= state >>> 17;
    state ^= state << 5;
    out[k] += click * state * NOISE_SCALE;
    click *= clickStep;
  }
}

/** Snare: a 185 Hz body plus high-passed noise, both decaying. */
export function renderSnare(out: Float32Array, t: VoiceTiming, velocity: number, random: () => number): void {
  const { offsetSeconds, sampleRateHz: sr, count } = t;
  const dt = 1 / sr;
  let body = velocity * 0.55 * Math.exp(-offsetSeconds / 0.045);
  const bodyStep = Math.exp(-dt / 0.045);
  let noise = velocity * 0.8 * Math.exp(-offsetSeconds / 0.11);
  const noiseStep = Math.exp(-dt / 0.11);
  let previous = 0;
  let state = noiseSeed(random);
  const increment = 185 * dt;
  let phase = (185 * offsetSeconds) % 1;
  for (let k = 0; k < count; k++) {
    state ^= state << 13;
    state ^= state >>> 17;
    state ^= state << 5;
    const white = state * NOISE_SCALE;
    const highPassed = white - 0.6 * previous; // tilts the noise towards the top, as a snare's wires
    previous = white;
    out[k] = body * sineOfPhase(phase) + noise * highPassed;
    phase += increment;
    if (phase >= 1) phase -= 1;
    body *= bodyStep;
    noise *= noiseStep;
  }
}

/** Hi-hat: noise through a second difference (a steep high-pass), short or long decay. */
export function renderHat(
  out: Float32Array,
  t: VoiceTiming,
  velocity: number,
  decaySeconds: number,
  random: () => number,
): void {
  const { offsetSeconds, sampleRateHz: sr, count } = t;
  let amp = velocity * Math.exp(-offsetSeconds / decaySeconds);
  const ampStep = Math.exp(-1 / (sr * decaySeconds));
  let x1 = 0;
  let x2 = 0;
  let state = noiseSeed(random);
  for (let k = 0; k < count; k++) {
    state ^= state << 13;
    state ^= state >>> 17;
    state ^= state << 5;
    const x0 = state * NOISE_SCALE;
    out[k] = amp * 0.5 * (x0 - 2 * x1 + x2);
    x2 = x1;
    x1 = x0;
    amp *= ampStep;
  }
}

/** Band-limited sawtooth step (polyBLEP), phase in [0, 1), increment = f / sr. */
function sawSample(phase: number, increment: number): number {
  let value = 2 * phase - 1;
  if (phase < increment) {
    const x = phase / increment;
    value -= x + x - x * x - 1;
  } else if (phase > 1 - increment) {
    const x = (phase - 1) / increment;
    value -= x * x + x + x + 1;
  }
  return value;
}

export interface SynthVoiceOptions {
  frequencyHz: number;
  durationSeconds: number;
  velocity: number;
  attackSeconds: number;
  decaySeconds: number;
  sustainLevel: number;
  /** Low-pass cutoff at rest and the extra the filter envelope adds at the onset, Hz. */
  cutoffHz: number;
  cutoffEnvelopeHz: number;
  cutoffDecaySeconds: number;
  /** 0 = sawtooth, 1 = triangle, in between a blend. */
  triangleMix: number;
  /** Starting phase in [0, 1): detuned voices start apart, as real ones do. */
  startPhase: number;
}

/** A subtractive voice: saw/triangle oscillator, ADSR amplitude, 2-pole low-pass with its own envelope. */
export function renderSynthVoice(out: Float32Array, t: VoiceTiming, o: SynthVoiceOptions): void {
  const { offsetSeconds, sampleRateHz: sr, count } = t;
  const dt = 1 / sr;
  const increment = o.frequencyHz / sr;
  let phase = (o.startPhase + offsetSeconds * o.frequencyHz) % 1;
  const decayStep = Math.exp(-dt / o.decaySeconds);
  let decay = Math.exp(-Math.max(0, offsetSeconds - o.attackSeconds) / o.decaySeconds);
  let filterEnvelope = Math.exp(-offsetSeconds / o.cutoffDecaySeconds);
  const filterStep = Math.exp(-dt / o.cutoffDecaySeconds);
  let y1 = 0;
  let y2 = 0;
  let coefficient = 0;
  let releaseStart = -1;
  for (let k = 0; k < count; k++) {
    const tau = offsetSeconds + k * dt;
    let envelope: number;
    if (tau < o.attackSeconds) {
      envelope = tau / o.attackSeconds;
    } else {
      envelope = o.sustainLevel + (1 - o.sustainLevel) * decay;
      decay *= decayStep;
    }
    if (tau >= o.durationSeconds) {
      if (releaseStart < 0) releaseStart = envelope;
      const r = 1 - (tau - o.durationSeconds) / RELEASE_SECONDS;
      envelope = r > 0 ? releaseStart * r : 0;
    }
    if ((k & 15) === 0) {
      // The cutoff moves slowly: updating the coefficient every 16 samples is inaudible.
      const cutoff = Math.min(o.cutoffHz + o.cutoffEnvelopeHz * filterEnvelope, 0.45 * sr);
      coefficient = 1 - Math.exp((-TWO_PI * cutoff) / sr);
    }
    const saw = sawSample(phase, increment);
    const triangle = 1 - 4 * Math.abs(phase - 0.5);
    const raw = saw + o.triangleMix * (triangle - saw);
    y1 += coefficient * (raw - y1);
    y2 += coefficient * (y1 - y2);
    out[k] = o.velocity * envelope * y2;
    phase += increment;
    if (phase >= 1) phase -= 1;
    filterEnvelope *= filterStep;
  }
}

/** Plucked bell for arpeggios and melody: a sine with a soft octave partial, fast decay. */
export function renderPluck(out: Float32Array, t: VoiceTiming, frequencyHz: number, velocity: number): void {
  const { offsetSeconds, sampleRateHz: sr, count } = t;
  const dt = 1 / sr;
  let amp = velocity * Math.exp(-offsetSeconds / 0.28);
  const ampStep = Math.exp(-dt / 0.28);
  let partial = Math.exp(-offsetSeconds / 0.07);
  const partialStep = Math.exp(-dt / 0.07);
  const increment = frequencyHz * dt;
  let phase = (frequencyHz * offsetSeconds) % 1;
  for (let k = 0; k < count; k++) {
    const tau = offsetSeconds + k * dt;
    const attack = tau < 0.002 ? tau / 0.002 : 1;
    const octave = phase < 0.5 ? 2 * phase : 2 * phase - 1;
    out[k] = attack * amp * (sineOfPhase(phase) + 0.3 * partial * sineOfPhase(octave));
    phase += increment;
    if (phase >= 1) phase -= 1;
    amp *= ampStep;
    partial *= partialStep;
  }
}
