// Short-time power spectra on the analysis grid: frames of 2048 centred on i·512, the
// signal reflect-padded by 1024 at both ends (librosa's center=True), meyda's "hanning"
// window (0.5 − 0.5·cos(2πn/(N−1))) so that the MFCC and chroma equal meyda's own.
import FFT from 'fft.js';
import { FRAME_SIZE, HOP, SPECTRUM_BINS, analysisFrameCount } from './constants.ts';

/** meyda's windowing.hanning(size), computed in doubles. */
export function meydaHanning(size: number): Float64Array {
  const window = new Float64Array(size);
  for (let i = 0; i < size; i++) window[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * i) / (size - 1));
  return window;
}

/** Reads centred, windowed frames of one signal and returns their power spectra. */
export class PowerSpectra {
  readonly frameCount: number;
  private readonly samples: Float32Array;
  private readonly window = meydaHanning(FRAME_SIZE);
  private readonly fft = new FFT(FRAME_SIZE);
  private readonly frame = new Float64Array(FRAME_SIZE);
  private readonly complex = new Float64Array(2 * FRAME_SIZE);
  private readonly pairInput = new Float64Array(2 * FRAME_SIZE);

  /** `samples`: (N,) mono at 22050 Hz, N > FRAME_SIZE / 2 (reflect padding needs it). */
  constructor(samples: Float32Array) {
    if (samples.length <= FRAME_SIZE / 2) {
      throw new RangeError(`need more than ${FRAME_SIZE / 2} samples for centred frames, got ${samples.length}`);
    }
    this.samples = samples;
    this.frameCount = analysisFrameCount(samples.length);
  }

  private windowed(index: number, target: Float64Array, stride: number, offset: number): void {
    const x = this.samples;
    const n = x.length;
    const start = index * HOP - FRAME_SIZE / 2;
    const window = this.window;
    if (start >= 0 && start + FRAME_SIZE <= n) {
      for (let i = 0; i < FRAME_SIZE; i++) target[i * stride + offset] = x[start + i] * window[i];
    } else {
      for (let i = 0; i < FRAME_SIZE; i++) {
        let j = start + i;
        // numpy's "reflect" (edge sample not repeated); one reflection suffices since n > 1024.
        if (j < 0) j = -j;
        else if (j >= n) j = 2 * (n - 1) - j;
        target[i * stride + offset] = j >= 0 && j < n ? x[j] * window[i] : 0;
      }
    }
  }

  /** Writes |X_k|², k = 0..1024, of frame `index` into `power` (SPECTRUM_BINS,). */
  read(index: number, power: Float64Array): void {
    this.windowed(index, this.frame, 1, 0);
    const out = this.complex;
    this.fft.realTransform(out, this.frame);
    for (let k = 0; k < SPECTRUM_BINS; k++) {
      const re = out[2 * k];
      const im = out[2 * k + 1];
      power[k] = re * re + im * im;
    }
  }

  /**
   * Power spectra of frames `index` and `index + 1` from one complex FFT (frame a in the
   * real part, b in the imaginary part: X_a = (Z_k + conj Z_{N−k}) / 2, X_b = (Z_k − conj Z_{N−k}) / 2i),
   * a third cheaper than two real transforms. `index + 1` may be past the end (then b is unused).
   */
  readPair(index: number, powerA: Float64Array, powerB: Float64Array): void {
    const z = this.pairInput;
    this.windowed(index, z, 2, 0);
    if (index + 1 < this.frameCount) this.windowed(index + 1, z, 2, 1);
    else for (let i = 0; i < FRAME_SIZE; i++) z[2 * i + 1] = 0;
    this.fft.transform(this.complex, z);
    splitPairSpectrum(this.complex, powerA, powerB);
  }
}

/**
 * From the complex FFT `out` (2·FRAME_SIZE interleaved) of frame a in the real part and
 * frame b in the imaginary part, the power spectra of a and b (shared by the whole-song
 * and the live analysis, so both give the same numbers).
 */
export function splitPairSpectrum(out: Float64Array, powerA: Float64Array, powerB: Float64Array): void {
  for (let k = 0; k < SPECTRUM_BINS; k++) {
    const m = k === 0 ? 0 : FRAME_SIZE - k;
    const zr = out[2 * k];
    const zi = out[2 * k + 1];
    const wr = out[2 * m];
    const wi = out[2 * m + 1];
    const aRe = 0.5 * (zr + wr);
    const aIm = 0.5 * (zi - wi);
    const bRe = 0.5 * (zi + wi);
    const bIm = 0.5 * (wr - zr);
    powerA[k] = aRe * aRe + aIm * aIm;
    powerB[k] = bRe * bRe + bIm * bIm;
  }
}
