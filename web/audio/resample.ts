// Anti-aliased sample-rate conversion with Kaiser-windowed sinc filters.
//
// The same code runs under Node and in the browser's worker, so both sides see the same
// 22050 Hz signal. Design, in fractions of the lower of the two Nyquist frequencies:
// passband flat to 0.8 (8.8 kHz at 22050 Hz out), stopband from 1.0 with 80 dB of
// rejection, so nothing above the output's Nyquist folds back.
//
// Downsampling (every common source rate) runs in two stages, because the sharp filter
// is long (~100 taps at 44.1 kHz, ~440 at 192 kHz): (1) that low-pass at the input rate,
// by FFT overlap-save (fir-stream.ts), then (2) band-limited interpolation to the output
// instants with a short kernel, which only has to keep the images of the now narrow-band
// signal (above fs_in − 11025 Hz) out. Upsampling (8–22 kHz sources) is one polyphase stage.
//
// Positions are exact rationals: output sample n sits at input position n·M/L with
// L/M = outRate/inRate in lowest terms. When L is small (every common rate: 44100 → L=1,
// 48000 → 147, 8000 → 441) each phase gets its own row of taps; for odd rates the
// table holds MAX_PHASES rows and interpolates linearly between neighbouring rows.
import { OverlapSaveFir } from './fir-stream.ts';
import { besselI0, kaiserBeta, kaiserLength, lowpassTaps, windowedSinc } from './kaiser.ts';

export interface ResamplerDesign {
  /** Passband edge as a fraction of the lower Nyquist frequency. */
  passbandEdge: number;
  /** Stopband edge as a fraction of the lower Nyquist frequency. */
  stopbandEdge: number;
  /** Stopband rejection, dB. */
  attenuationDb: number;
}

export const DEFAULT_RESAMPLER_DESIGN: Readonly<ResamplerDesign> = Object.freeze({
  passbandEdge: 0.8,
  stopbandEdge: 1.0,
  attenuationDb: 80,
});

const MAX_PHASES = 1024;

function gcd(a: number, b: number): number {
  let x = Math.abs(a);
  let y = Math.abs(b);
  while (y !== 0) [x, y] = [y, x % y];
  return x;
}

/** The polyphase kernel table of one stage. */
interface Kernel {
  /** Taps per phase (2·halfWidth), input samples. */
  taps: number;
  halfWidth: number;
  /** Rows of the table; row p is the kernel for fractional position p/phaseCount. */
  phaseCount: number;
  /** (phaseCount + 1, taps): the extra row (= phase 1.0) lets interpolation read row p+1. */
  table: Float32Array;
}

/** cutoff and transition in cycles per input sample. */
function designKernel(phaseCount: number, cutoff: number, transition: number, attenuationDb: number): Kernel {
  const length = kaiserLength(attenuationDb, transition);
  // Even half-width: taps are a multiple of 4, for the 4-accumulator loop in produce().
  const halfWidth = 2 * Math.ceil(length / 4);
  const taps = 2 * halfWidth;
  const beta = kaiserBeta(attenuationDb);
  const i0Beta = besselI0(beta);
  const table = new Float32Array((phaseCount + 1) * taps);
  const row = new Float64Array(taps);
  for (let p = 0; p <= phaseCount; p++) {
    const phase = p / phaseCount;
    let sum = 0;
    for (let k = 0; k < taps; k++) {
      // Tap k multiplies input sample (i − halfWidth + 1 + k); its distance from the output position i + phase:
      row[k] = windowedSinc(k - halfWidth + 1 - phase, cutoff, halfWidth, beta, i0Beta);
      sum += row[k];
    }
    for (let k = 0; k < taps; k++) table[p * taps + k] = row[k] / sum;
  }
  return { taps, halfWidth, phaseCount, table };
}

/** No taps: output n is input sample n·down + offset (only valid when up = 1). */
const PICK_KERNEL: Kernel = Object.freeze({ taps: 0, halfWidth: 1, phaseCount: 1, table: new Float32Array(0) });

const kernelCache = new Map<string, Kernel>();

function cachedKernel(phaseCount: number, cutoff: number, transition: number, attenuationDb: number): Kernel {
  const key = `${phaseCount}/${cutoff}/${transition}/${attenuationDb}`;
  let kernel = kernelCache.get(key);
  if (!kernel) {
    kernel = designKernel(phaseCount, cutoff, transition, attenuationDb);
    kernelCache.set(key, kernel);
  }
  return kernel;
}

/**
 * Evaluates a stream at the instants n·down/up + offset (input samples) with a polyphase
 * kernel; zeros before the stream's start and after its end.
 */
class PolyphaseStage {
  private readonly up: number;
  private readonly down: number;
  private readonly offset: number;
  private readonly kernel: Kernel;
  /** Unconsumed input, preceded by halfWidth samples of history; (bufferLength,). */
  private buffer: Float32Array;
  private bufferLength: number;
  /** Absolute input index of buffer[0] (negative at the start: the zero history). */
  private bufferStart: number;
  private outputCount = 0;
  /** Outputs past this are never produced (set once the stream's length is known). */
  maxOutputs = Number.POSITIVE_INFINITY;

  constructor(up: number, down: number, offset: number, kernel: Kernel) {
    this.up = up;
    this.down = down;
    this.offset = offset;
    this.kernel = kernel;
    const history = kernel.halfWidth;
    this.buffer = new Float32Array(Math.max(4096, 2 * history + 4096));
    this.bufferLength = history;
    this.bufferStart = -history;
  }

  push(input: Float32Array): Float32Array {
    this.append(input);
    return this.produce(-1);
  }

  /** Appends the zeros the last outputs need and returns outputs up to `totalOutputs`. */
  finish(totalOutputs: number): Float32Array {
    this.append(new Float32Array(this.kernel.halfWidth + this.offset + 2));
    return this.produce(totalOutputs);
  }

  private append(input: Float32Array): void {
    const needed = this.bufferLength + input.length;
    if (needed > this.buffer.length) {
      const grown = new Float32Array(Math.max(needed, 2 * this.buffer.length));
      grown.set(this.buffer.subarray(0, this.bufferLength));
      this.buffer = grown;
    }
    this.buffer.set(input, this.bufferLength);
    this.bufferLength += input.length;
  }

  private produce(totalOutputs: number): Float32Array {
    const { taps, halfWidth, phaseCount, table } = this.kernel;
    const { up, down, offset } = this;
    const exact = phaseCount === up;
    const availableEnd = this.bufferStart + this.bufferLength; // exclusive absolute index
    let last: number;
    if (totalOutputs >= 0) last = totalOutputs;
    else {
      // Outputs n whose centre floor(n·down/up) + offset ≤ maxCentre, i.e. n < (maxCentre − offset + 1)·up/down.
      const maxCentre = availableEnd - 1 - halfWidth;
      last = maxCentre < offset ? 0 : Math.ceil(((maxCentre - offset + 1) * up) / down);
      last = Math.min(last, this.maxOutputs);
    }
    const count = Math.max(0, last - this.outputCount);
    const out = new Float32Array(count);
    const buffer = this.buffer;
    const start = this.bufferStart;
    for (let j = 0; j < count; j++) {
      const n = this.outputCount + j;
      const numerator = n * down;
      const whole = Math.floor(numerator / up);
      const remainder = numerator - whole * up;
      const base = whole + offset - halfWidth + 1 - start;
      let acc = 0;
      if (taps === 0) {
        acc = buffer[base];
      } else if (exact) {
        // Four independent sums: one running sum is bound by the floating-point add latency.
        const row = remainder * taps;
        let a0 = 0;
        let a1 = 0;
        let a2 = 0;
        let a3 = 0;
        for (let k = 0; k < taps; k += 4) {
          a0 += buffer[base + k] * table[row + k];
          a1 += buffer[base + k + 1] * table[row + k + 1];
          a2 += buffer[base + k + 2] * table[row + k + 2];
          a3 += buffer[base + k + 3] * table[row + k + 3];
        }
        acc = a0 + a1 + (a2 + a3);
      } else {
        const position = (remainder / up) * phaseCount;
        const p = Math.floor(position);
        const frac = position - p;
        const row0 = p * taps;
        const row1 = row0 + taps;
        let acc1 = 0;
        for (let k = 0; k < taps; k++) {
          const x = buffer[base + k];
          acc += x * table[row0 + k];
          acc1 += x * table[row1 + k];
        }
        acc += frac * (acc1 - acc);
      }
      out[j] = acc;
    }
    this.outputCount += count;
    // Drop input no later output can need (keep halfWidth of history before the next centre).
    const nextCentre = Math.floor((this.outputCount * down) / up) + offset;
    const keepFrom = Math.min(nextCentre - halfWidth + 1, availableEnd) - start;
    if (keepFrom > 0) {
      buffer.copyWithin(0, keepFrom, this.bufferLength);
      this.bufferLength -= keepFrom;
      this.bufferStart += keepFrom;
    }
    return out;
  }
}

function concat(a: Float32Array, b: Float32Array): Float32Array {
  if (a.length === 0) return b;
  if (b.length === 0) return a;
  const out = new Float32Array(a.length + b.length);
  out.set(a);
  out.set(b, a.length);
  return out;
}

/**
 * Converts a stream of mono samples from one rate to another. Feed chunks with `push`,
 * then call `flush` once; the concatenated outputs are ceil(inputLength · out / in) samples,
 * output sample n being the band-limited input at time n / outRateHz, whatever the chunking.
 */
export class StreamingResampler {
  readonly inRateHz: number;
  readonly outRateHz: number;
  private readonly up: number;
  private readonly down: number;
  private readonly lowpass: OverlapSaveFir | null;
  private readonly stage: PolyphaseStage | null;
  private inputCount = 0;
  private flushed = false;

  constructor(inRateHz: number, outRateHz: number, design: ResamplerDesign = DEFAULT_RESAMPLER_DESIGN) {
    if (!(inRateHz > 0 && outRateHz > 0 && Number.isInteger(inRateHz) && Number.isInteger(outRateHz))) {
      throw new RangeError(`sample rates must be positive integers, got ${inRateHz} → ${outRateHz} Hz`);
    }
    this.inRateHz = inRateHz;
    this.outRateHz = outRateHz;
    const g = gcd(inRateHz, outRateHz);
    this.up = outRateHz / g;
    this.down = inRateHz / g;
    const phases = Math.min(this.up, MAX_PHASES);
    const { passbandEdge: pass, stopbandEdge: stop, attenuationDb: a } = design;
    if (inRateHz === outRateHz) {
      this.lowpass = null;
      this.stage = null;
    } else if (outRateHz > inRateHz) {
      // Cycles per input sample; the lower Nyquist is the input's (0.5).
      this.lowpass = null;
      this.stage = new PolyphaseStage(this.up, this.down, 0, cachedKernel(phases, 0.25 * (pass + stop), 0.5 * (stop - pass), a));
    } else {
      const nyquist = (0.5 * outRateHz) / inRateHz; // output Nyquist, cycles per input sample
      const taps = lowpassTaps(0.5 * nyquist * (pass + stop), nyquist * (stop - pass), a);
      this.lowpass = new OverlapSaveFir(taps);
      // Stage 2 passes the low-passed band (< pass·nyquist) and rejects its images (> 1 − stop·nyquist).
      const passEdge = pass * nyquist;
      const stopEdge = 1 - stop * nyquist;
      // Integer ratios (44.1, 88.2, 176.4 kHz) land on input samples: stage 2 just picks them.
      const kernel = this.up === 1 ? PICK_KERNEL : cachedKernel(phases, 0.5 * (passEdge + stopEdge), stopEdge - passEdge, a);
      this.stage = new PolyphaseStage(this.up, this.down, (taps.length - 1) / 2, kernel);
    }
  }

  /** Consumes a chunk; returns the output samples that are now complete. */
  push(input: Float32Array): Float32Array {
    if (this.flushed) throw new Error('StreamingResampler: push after flush');
    this.inputCount += input.length;
    if (!this.stage) return input.slice();
    return this.stage.push(this.lowpass ? this.lowpass.push(input) : input);
  }

  /** Ends the stream (zeros after the last sample) and returns the remaining output. */
  flush(): Float32Array {
    if (this.flushed || !this.stage) {
      this.flushed = true;
      return new Float32Array(0);
    }
    this.flushed = true;
    const total = Math.ceil((this.inputCount * this.up) / this.down);
    this.stage.maxOutputs = total;
    const tail = this.lowpass ? this.stage.push(this.lowpass.flush()) : new Float32Array(0);
    return concat(tail, this.stage.finish(total));
  }
}

/** Whole-signal conversion; returns the input itself when the rates are equal. */
export function resample(samples: Float32Array, inRateHz: number, outRateHz: number): Float32Array {
  if (inRateHz === outRateHz) return samples;
  const resampler = new StreamingResampler(inRateHz, outRateHz);
  return concat(resampler.push(samples), resampler.flush());
}

/** Averages channels into one (each channel weighs the same, LFE included). */
export function downmixToMono(channels: readonly Float32Array[]): Float32Array {
  if (channels.length === 0) return new Float32Array(0);
  if (channels.length === 1) return channels[0];
  const length = Math.min(...channels.map((c) => c.length));
  const out = new Float32Array(length);
  if (channels.length === 2) {
    const [left, right] = channels;
    for (let i = 0; i < length; i++) out[i] = 0.5 * (left[i] + right[i]);
    return out;
  }
  const sum = new Float64Array(length);
  for (const channel of channels) {
    for (let i = 0; i < length; i++) sum[i] += channel[i];
  }
  const scale = 1 / channels.length;
  for (let i = 0; i < length; i++) out[i] = sum[i] * scale;
  return out;
}
