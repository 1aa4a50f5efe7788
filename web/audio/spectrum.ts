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

  /** `samples`: (N,) mono at 22050 Hz, N > FRAME_SIZE / 2 (reflect padding needs it). */
  constructor(samples: Float32Array) {
    if (samples.length <= FRAME_SIZE / 2) {
      throw new RangeError(`need more than ${FRAME_SIZE / 2} samples for centred frames, got ${samples.length}`);
    }
    this.samples = samples;
    this.frameCount = analysisFrameCount(samples.length);
  }

  /** Writes |X_k|², k = 0..1024, of frame `index` into `power` (SPECTRUM_BINS,). */
  read(index: number, power: Float64Array): void {
    const x = this.samples;
    const n = x.length;
    const start = index * HOP - FRAME_SIZE / 2;
    const frame = this.frame;
    const window = this.window;
    if (start >= 0 && start + FRAME_SIZE <= n) {
      for (let i = 0; i < FRAME_SIZE; i++) frame[i] = x[start + i] * window[i];
    } else {
      for (let i = 0; i < FRAME_SIZE; i++) {
        let j = start + i;
        // numpy's "reflect" (edge sample not repeated); one reflection suffices since n > 1024.
        if (j < 0) j = -j;
        else if (j >= n) j = 2 * (n - 1) - j;
        frame[i] = x[j] * window[i];
      }
    }
    const out = this.complex;
    this.fft.realTransform(out, frame);
    for (let k = 0; k < SPECTRUM_BINS; k++) {
      const re = out[2 * k];
      const im = out[2 * k + 1];
      power[k] = re * re + im * im;
    }
  }
}
