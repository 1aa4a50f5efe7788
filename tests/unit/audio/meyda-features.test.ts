import Meyda from 'meyda';
import { describe, expect, it } from 'vitest';
import { CHROMA_BINS, FRAME_SIZE, HOP, MFCC_COEFFICIENTS, SPECTRUM_BINS } from '../../../web/audio/constants.ts';
import { MeydaFeatures, configureMeyda } from '../../../web/audio/meyda-features.ts';
import { PowerSpectra } from '../../../web/audio/spectrum.ts';

function music(seconds: number): Float32Array {
  const n = Math.round(seconds * 22050);
  const x = new Float32Array(n);
  let seed = 12345;
  for (let i = 0; i < n; i++) {
    seed = (seed * 1103515245 + 12345) >>> 0;
    const noise = (seed / 2 ** 32 - 0.5) * 0.05;
    const t = i / 22050;
    x[i] = 0.3 * Math.sin(2 * Math.PI * 220 * t) + 0.2 * Math.sin(2 * Math.PI * 329.63 * t) * (1 + Math.sin(t * 3)) + noise;
  }
  return x;
}

describe('MeydaFeatures (meyda MFCC and chroma over one shared spectrum)', () => {
  it('equals Meyda.extract("mfcc"/"chroma") frame by frame', () => {
    const x = music(1.5);
    const spectra = new PowerSpectra(x);
    const features = new MeydaFeatures();
    const power = new Float64Array(SPECTRUM_BINS);
    const mfcc = new Float32Array(MFCC_COEFFICIENTS);
    const chroma = new Float32Array(CHROMA_BINS);
    let compared = 0;
    for (let i = 3; i < spectra.frameCount - 3; i += 7) {
      spectra.read(i, power);
      features.compute(power, mfcc, 0, chroma, 0);
      configureMeyda();
      const start = i * HOP - FRAME_SIZE / 2;
      const reference = Meyda.extract(['mfcc', 'chroma'], x.slice(start, start + FRAME_SIZE));
      const refMfcc = reference?.mfcc ?? [];
      const refChroma = reference?.chroma ?? [];
      const scale = Math.max(...refMfcc.map(Math.abs));
      for (let j = 0; j < MFCC_COEFFICIENTS; j++) expect(Math.abs(mfcc[j] - refMfcc[j])).toBeLessThan(1e-5 * scale);
      for (let j = 0; j < CHROMA_BINS; j++) expect(chroma[j]).toBeCloseTo(refChroma[j], 5);
      compared++;
    }
    expect(compared).toBeGreaterThan(5);
  });

  it('gets the same spectra from one complex FFT per pair of frames as from one real FFT per frame', () => {
    const x = music(0.5);
    const spectra = new PowerSpectra(x);
    const single = new Float64Array(SPECTRUM_BINS);
    const a = new Float64Array(SPECTRUM_BINS);
    const b = new Float64Array(SPECTRUM_BINS);
    for (const i of [0, 3, spectra.frameCount - 2]) {
      spectra.readPair(i, a, b);
      spectra.read(i, single);
      const scale = Math.max(...single);
      for (let k = 0; k < SPECTRUM_BINS; k++) expect(Math.abs(a[k] - single[k])).toBeLessThan(1e-9 * scale);
      spectra.read(i + 1, single);
      for (let k = 0; k < SPECTRUM_BINS; k++) expect(Math.abs(b[k] - single[k])).toBeLessThan(1e-9 * scale);
    }
  });

  it('gives digital silence no chroma, even beside a loud frame sharing its FFT, but keeps a −100 dBFS tone', () => {
    const n = 22050;
    const x = new Float32Array(n);
    for (let i = 11264; i < n; i++) x[i] = 0.9 * Math.sin((2 * Math.PI * 440 * i) / 22050);
    const spectra = new PowerSpectra(x);
    const a = new Float64Array(SPECTRUM_BINS);
    const b = new Float64Array(SPECTRUM_BINS);
    const mfcc = new Float32Array(MFCC_COEFFICIENTS);
    const chroma = new Float32Array(CHROMA_BINS);
    const features = new MeydaFeatures();
    // Frame 20 (samples 9216..11263) is silent, frame 21 (9728..11775) holds the tone's onset.
    spectra.readPair(20, a, b);
    expect(Math.max(...b)).toBeGreaterThan(1e3);
    features.compute(a, mfcc, 0, chroma, 0);
    expect(Array.from(chroma)).toEqual(new Array(12).fill(0));
    const quiet = Float32Array.from({ length: n }, (_, i) => 1e-5 * Math.sin((2 * Math.PI * 440 * i) / 22050));
    new PowerSpectra(quiet).read(20, a);
    features.compute(a, mfcc, 0, chroma, 0);
    expect(Array.from(chroma).indexOf(1)).toBe(9);
  });

  it('puts an A4 tone in chroma bin A (meyda starts its chroma at C)', () => {
    const n = 22050;
    const x = new Float32Array(n);
    for (let i = 0; i < n; i++) x[i] = 0.5 * Math.sin((2 * Math.PI * 440 * i) / 22050);
    const spectra = new PowerSpectra(x);
    const power = new Float64Array(SPECTRUM_BINS);
    const mfcc = new Float32Array(MFCC_COEFFICIENTS);
    const chroma = new Float32Array(CHROMA_BINS);
    spectra.read(20, power);
    new MeydaFeatures().compute(power, mfcc, 0, chroma, 0);
    expect(Array.from(chroma).indexOf(1)).toBe(9);
  });
});
