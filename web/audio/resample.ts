// Anti-aliased sample-rate conversion: a Kaiser-windowed sinc, applied polyphase.
//
// The same code runs under Node and in the browser's worker, so both sides see the same
// 22050 Hz signal. Design, in fractions of the lower of the two Nyquist frequencies:
// passband flat to 0.8 (8.8 kHz at 22050 Hz out), stopband from 1.0 with 80 dB of
// rejection, so nothing above the output's Nyquist folds back. The cut-off sits in the
// middle of the transition band; every phase's taps are normalized to unit DC gain.
//
// Positions are exact rationals: output sample n sits at input position n·M/L with
// L/M = outRate/inRate in lowest terms. When L is small (every common rate: 44100 → L=1,
// 48000 → 147, 8000 → 441) each phase gets its own row of taps; for odd rates the
// table holds MAX_PHASES rows and interpolates linearly between neighbouring rows.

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

/** Zeroth-order modified Bessel function of the first kind (series; converges fast for β ≤ 20). */
function besselI0(x: number): number {
  let sum = 1;
  let term = 1;
  const q = (x * x) / 4;
  for (let k = 1; k < 64; k++) {
    term *= q / (k * k);
    sum += term;
    if (term < sum * 1e-17) break;
  }
  return sum;
}

function kaiserBeta(attenuationDb: number): number {
  if (attenuationDb > 50) return 0.1102 * (attenuationDb - 8.7);
  if (attenuationDb >= 21) return 0.5842 * (attenuationDb - 21) ** 0.4 + 0.07886 * (attenuationDb - 21);
  return 0;
}

/** The polyphase kernel table for one rate pair. */
interface Kernel {
  /** Taps per phase (2·halfWidth), input samples. */
  taps: number;
  halfWidth: number;
  /** Rows of the table; row p is the kernel for fractional position p/phaseCount. */
  phaseCount: number;
  /** (phaseCount + 1, taps): the extra row (= phase 1.0) lets interpolation read row p+1. */
  table: Float32Array;
}

function designKernel(inRateHz: number, outRateHz: number, phaseCount: number, design: ResamplerDesign): Kernel {
  const ratio = Math.min(1, outRateHz / inRateHz);
  // Frequencies in cycles per input sample.
  const lowerNyquist = 0.5 * ratio;
  const cutoff = lowerNyquist * 0.5 * (design.passbandEdge + design.stopbandEdge);
  const transition = lowerNyquist * (design.stopbandEdge - design.passbandEdge);
  const length = Math.ceil((design.attenuationDb - 7.95) / (14.36 * transition)) + 1;
  // Even half-width: taps are a multiple of 4, for the 4-accumulator loop in produce().
  const halfWidth = 2 * Math.ceil(length / 4);
  const taps = 2 * halfWidth;
  const beta = kaiserBeta(design.attenuationDb);
  const i0Beta = besselI0(beta);
  const table = new Float32Array((phaseCount + 1) * taps);
  const row = new Float64Array(taps);
  for (let p = 0; p <= phaseCount; p++) {
    const phase = p / phaseCount;
    let sum = 0;
    for (let k = 0; k < taps; k++) {
      // Tap k multiplies input sample (i - halfWidth + 1 + k); its distance from the output position i + phase:
      const t = k - halfWidth + 1 - phase;
      const u = t / halfWidth;
      const window = Math.abs(u) >= 1 ? 0 : besselI0(beta * Math.sqrt(1 - u * u)) / i0Beta;
      const x = 2 * cutoff * t;
      const sinc = x === 0 ? 1 : Math.sin(Math.PI * x) / (Math.PI * x);
      row[k] = 2 * cutoff * sinc * window;
      sum += row[k];
    }
    for (let k = 0; k < taps; k++) table[p * taps + k] = row[k] / sum;
  }
  return { taps, halfWidth, phaseCount, table };
}

const kernelCache = new Map<string, Kernel>();

function kernelFor(inRateHz: number, outRateHz: number, up: number, design: ResamplerDesign): Kernel {
  const phaseCount = Math.min(up, MAX_PHASES);
  const key = `${inRateHz}/${outRateHz}/${phaseCount}/${design.passbandEdge}/${design.stopbandEdge}/${design.attenuationDb}`;
  let kernel = kernelCache.get(key);
  if (!kernel) {
    kernel = designKernel(inRateHz, outRateHz, phaseCount, design);
    kernelCache.set(key, kernel);
  }
  return kernel;
}

/**
 * Converts a stream of mono samples from one rate to another. Feed chunks with `push`,
 * then call `flush` once; the concatenated outputs are ceil(inputLength · out / in) samples,
 * output sample n being the band-limited input at time n / outRateHz.
 */
export class StreamingResampler {
  readonly inRateHz: number;
  readonly outRateHz: number;
  private readonly up: number;
  private readonly down: number;
  private readonly kernel: Kernel;
  /** Unconsumed input, preceded by halfWidth samples of history; (bufferLength,). */
  private buffer: Float32Array;
  private bufferLength: number;
  /** Absolute input index of buffer[0] (negative at the start: the zero history). */
  private bufferStart: number;
  private inputCount = 0;
  private outputCount = 0;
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
    this.kernel = kernelFor(inRateHz, outRateHz, this.up, design);
    const history = this.kernel.halfWidth;
    this.buffer = new Float32Array(Math.max(4096, 2 * history + 4096));
    this.bufferLength = history; // zeros before the first sample
    this.bufferStart = -history;
  }

  /** Consumes a chunk; returns the output samples that are now complete. */
  push(input: Float32Array): Float32Array {
    if (this.flushed) throw new Error('StreamingResampler: push after flush');
    this.append(input);
    this.inputCount += input.length;
    return this.produce(false);
  }

  /** Ends the stream (zeros after the last sample) and returns the remaining output. */
  flush(): Float32Array {
    if (this.flushed) return new Float32Array(0);
    this.append(new Float32Array(this.kernel.halfWidth + 1));
    this.flushed = true;
    return this.produce(true);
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

  private produce(final: boolean): Float32Array {
    const { taps, halfWidth, phaseCount, table } = this.kernel;
    const up = this.up;
    const down = this.down;
    const exact = phaseCount === up;
    // Output n needs input up to floor(n·down/up) + halfWidth.
    const availableEnd = this.bufferStart + this.bufferLength; // exclusive absolute index
    let last: number;
    if (final) {
      last = Math.ceil((this.inputCount * up) / down); // total output count
    } else {
      const maxCentre = availableEnd - 1 - halfWidth;
      // Outputs n with floor(n·down/up) ≤ maxCentre, i.e. n < (maxCentre + 1)·up/down.
      last = maxCentre < 0 ? 0 : Math.ceil(((maxCentre + 1) * up) / down);
    }
    const count = Math.max(0, last - this.outputCount);
    const out = new Float32Array(count);
    const buffer = this.buffer;
    const start = this.bufferStart;
    for (let j = 0; j < count; j++) {
      const n = this.outputCount + j;
      const numerator = n * down;
      const centre = Math.floor(numerator / up);
      const remainder = numerator - centre * up;
      const base = centre - halfWidth + 1 - start;
      let acc = 0;
      if (exact) {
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
    const nextCentre = Math.floor((this.outputCount * down) / up);
    const keepFrom = Math.min(nextCentre - halfWidth + 1, availableEnd) - start;
    if (keepFrom > 0) {
      buffer.copyWithin(0, keepFrom, this.bufferLength);
      this.bufferLength -= keepFrom;
      this.bufferStart += keepFrom;
    }
    return out;
  }
}

/** Whole-signal conversion; returns the input itself when the rates are equal. */
export function resample(samples: Float32Array, inRateHz: number, outRateHz: number): Float32Array {
  if (inRateHz === outRateHz) return samples;
  const resampler = new StreamingResampler(inRateHz, outRateHz);
  const head = resampler.push(samples);
  const tail = resampler.flush();
  if (tail.length === 0) return head;
  const out = new Float32Array(head.length + tail.length);
  out.set(head);
  out.set(tail, head.length);
  return out;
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
