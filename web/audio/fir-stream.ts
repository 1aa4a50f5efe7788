// Streaming FIR filtering by FFT overlap-save: c = h ∗ x (full convolution, c[m] for
// m = 0, 1, ...), at a cost independent of the filter's length. Blocks sit at fixed
// positions of the stream and are transformed two at a time (one real block in the real
// part, the next in the imaginary part of one complex FFT: h is real, so the two results
// come back apart), so the output does not depend on how the input was chunked.
import FFT from 'fft.js';

export class OverlapSaveFir {
  private readonly taps: number;
  private readonly size: number;
  /** New outputs per block. */
  private readonly step: number;
  private readonly fft: FFT;
  /** (2·size,) interleaved spectrum of h zero-padded to size. */
  private readonly spectrum: Float64Array;
  private readonly work = { z: new Float64Array(0), out: new Float64Array(0) };
  /** Input from absolute index outputCount − (taps − 1): history then unprocessed samples. */
  private pending: Float32Array;
  private pendingLength: number;
  private inputCount = 0;
  private outputCount = 0;

  constructor(h: Float64Array) {
    this.taps = h.length;
    let size = 4096;
    while (size < 4 * h.length) size *= 2;
    this.size = size;
    this.step = size - h.length + 1;
    this.fft = new FFT(size);
    const padded = new Float64Array(2 * size);
    for (let j = 0; j < h.length; j++) padded[2 * j] = h[j];
    this.spectrum = new Float64Array(2 * size);
    this.fft.transform(this.spectrum, padded);
    this.work.z = new Float64Array(2 * size);
    this.work.out = new Float64Array(2 * size);
    this.pending = new Float32Array(4 * size);
    this.pendingLength = h.length - 1; // zero history before the first sample
  }

  /** Consumes input; returns the outputs of every complete pair of blocks. */
  push(input: Float32Array): Float32Array {
    this.append(input, input.length);
    this.inputCount += input.length;
    return this.run(false);
  }

  /** Ends the input (zeros after it); returns the rest, up to m = inputs + taps − 2. */
  flush(): Float32Array {
    return this.run(true);
  }

  private append(input: Float32Array | null, length: number): void {
    const needed = this.pendingLength + length;
    if (needed > this.pending.length) {
      const grown = new Float32Array(Math.max(needed, 2 * this.pending.length));
      grown.set(this.pending.subarray(0, this.pendingLength));
      this.pending = grown;
    }
    if (input) this.pending.set(input, this.pendingLength);
    else this.pending.fill(0, this.pendingLength, needed);
    this.pendingLength = needed;
  }

  private run(final: boolean): Float32Array {
    const { size, step, taps } = this;
    const history = taps - 1;
    const total = this.inputCount + taps - 1; // full convolution length
    if (final) {
      // Zeros so that the last (possibly half-empty) pair of blocks is complete.
      const remaining = total - this.outputCount;
      const blocks = Math.ceil(remaining / step);
      const pairs = Math.ceil(blocks / 2);
      const have = this.pendingLength - history;
      this.append(null, Math.max(0, pairs * 2 * step - have));
    }
    const pairsReady = Math.floor((this.pendingLength - history) / (2 * step));
    const produced = pairsReady * 2 * step;
    const count = final ? Math.max(0, total - this.outputCount) : produced;
    const out = new Float32Array(Math.min(count, produced));
    const { z, out: y } = this.work;
    const h = this.spectrum;
    const pending = this.pending;
    for (let p = 0; p < pairsReady; p++) {
      const a = p * 2 * step; // block a's window starts here in `pending`
      const b = a + step;
      for (let i = 0; i < size; i++) {
        z[2 * i] = pending[a + i];
        z[2 * i + 1] = pending[b + i];
      }
      this.fft.transform(y, z);
      for (let k = 0; k < size; k++) {
        const re = y[2 * k];
        const im = y[2 * k + 1];
        const hr = h[2 * k];
        const hi = h[2 * k + 1];
        z[2 * k] = re * hr - im * hi;
        z[2 * k + 1] = re * hi + im * hr;
      }
      this.fft.inverseTransform(y, z);
      const base = p * 2 * step;
      const endA = Math.min(step, out.length - base);
      const endB = Math.min(step, out.length - base - step);
      for (let i = 0; i < endA; i++) out[base + i] = y[2 * (history + i)];
      for (let i = 0; i < endB; i++) out[base + step + i] = y[2 * (history + i) + 1];
    }
    // Keep the last taps − 1 samples before the next block as history.
    const consumed = produced;
    this.pending.copyWithin(0, consumed, this.pendingLength);
    this.pendingLength -= consumed;
    this.outputCount += out.length;
    return out;
  }
}
