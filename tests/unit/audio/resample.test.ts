import { describe, expect, it } from 'vitest';
import { StreamingResampler, downmixToMono, resample } from '../../../web/audio/resample.ts';

const OUT_HZ = 22050;

function tone(frequencyHz: number, sampleRateHz: number, seconds: number, amplitude = 0.5): Float32Array {
  const n = Math.round(seconds * sampleRateHz);
  const x = new Float32Array(n);
  for (let i = 0; i < n; i++) x[i] = amplitude * Math.sin((2 * Math.PI * frequencyHz * i) / sampleRateHz);
  return x;
}

/** RMS over the middle of the signal (away from the start/end transients). */
function middleRms(x: Float32Array): number {
  const from = Math.floor(x.length * 0.2);
  const to = Math.floor(x.length * 0.8);
  let sum = 0;
  for (let i = from; i < to; i++) sum += x[i] * x[i];
  return Math.sqrt(sum / (to - from));
}

const db = (ratio: number): number => 20 * Math.log10(ratio);

describe('StreamingResampler (Kaiser windowed sinc, polyphase)', () => {
  const rates = [8000, 11025, 16000, 44100, 48000, 96000, 192000, 44056];

  it.each(rates)('keeps the passband flat within 0.01 dB from %i Hz', (inHz) => {
    const edge = 0.8 * 0.5 * Math.min(inHz, OUT_HZ);
    for (const f of [100, 1000, 0.5 * edge, edge]) {
      const y = resample(tone(f, inHz, 0.3), inHz, OUT_HZ);
      expect(Math.abs(db(middleRms(y) / (0.5 / Math.SQRT2)))).toBeLessThan(0.01);
    }
  });

  it.each([44100, 48000, 96000, 192000, 44056])('rejects what would alias (≥ 11025 Hz) by ≥ 75 dB from %i Hz', (inHz) => {
    for (const f of [11100, 12000, 15000, 0.45 * inHz]) {
      const y = resample(tone(f, inHz, 0.3), inHz, OUT_HZ);
      expect(db(middleRms(y) / (0.5 / Math.SQRT2))).toBeLessThan(-75);
    }
  });

  it('rejects the images of upsampling by ≥ 75 dB (8 kHz in: a 3 kHz tone has no 5 kHz image)', () => {
    const y = resample(tone(3000, 8000, 0.5), 8000, OUT_HZ);
    // Remove the 3 kHz tone by least squares (sin/cos fit), what is left is images + error.
    const n = y.length;
    let ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
    const from = Math.floor(n * 0.2), to = Math.floor(n * 0.8);
    for (let i = from; i < to; i++) {
      const s = Math.sin((2 * Math.PI * 3000 * i) / OUT_HZ), c = Math.cos((2 * Math.PI * 3000 * i) / OUT_HZ);
      ss += s * s; sc += s * c; cc += c * c; ys += y[i] * s; yc += y[i] * c;
    }
    const det = ss * cc - sc * sc;
    const a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
    let residual = 0;
    for (let i = from; i < to; i++) {
      const r = y[i] - a * Math.sin((2 * Math.PI * 3000 * i) / OUT_HZ) - b * Math.cos((2 * Math.PI * 3000 * i) / OUT_HZ);
      residual += r * r;
    }
    expect(db(Math.sqrt(residual / (to - from)) / (0.5 / Math.SQRT2))).toBeLessThan(-75);
  });

  it('gives ceil(N · out / in) samples, aligned in time (no delay)', () => {
    for (const inHz of rates) {
      const n = inHz; // one second
      const x = tone(440, inHz, 1);
      const y = resample(x, inHz, OUT_HZ);
      expect(y.length).toBe(Math.ceil((n * OUT_HZ) / inHz));
      // A 440 Hz sine resampled keeps its phase: y[m] ≈ 0.5 sin(2π·440·m/22050).
      for (const m of [5000, 11000, 15000]) expect(y[m]).toBeCloseTo(0.5 * Math.sin((2 * Math.PI * 440 * m) / OUT_HZ), 3);
    }
  });

  it('gives identical output whatever the chunking (so Node and the worker agree)', () => {
    for (const inHz of [44100, 48000, 8000, 44056]) {
      const x = tone(1234, inHz, 0.7);
      const whole = resample(x, inHz, OUT_HZ);
      const r = new StreamingResampler(inHz, OUT_HZ);
      const parts: Float32Array[] = [];
      let i = 0;
      let size = 1;
      while (i < x.length) {
        parts.push(r.push(x.subarray(i, Math.min(x.length, i + size))));
        i += size;
        size = (size * 7 + 3) % 5000 + 1;
      }
      parts.push(r.flush());
      const joined = new Float32Array(parts.reduce((s, p) => s + p.length, 0));
      let o = 0;
      for (const p of parts) {
        joined.set(p, o);
        o += p.length;
      }
      expect(joined).toEqual(whole);
    }
  });

  it('passes 22050 Hz through untouched and refuses bad rates', () => {
    const x = tone(100, OUT_HZ, 0.1);
    expect(resample(x, OUT_HZ, OUT_HZ)).toBe(x);
    expect(() => new StreamingResampler(0, OUT_HZ)).toThrow(/positive integers/);
    expect(() => new StreamingResampler(44100.5, OUT_HZ)).toThrow(/positive integers/);
  });
});

describe('downmixToMono', () => {
  it('averages any number of channels', () => {
    const channels = [1, 2, 3, 4, 5, 6].map((v) => new Float32Array([v, -v]));
    expect(Array.from(downmixToMono(channels))).toEqual([3.5, -3.5]);
    expect(Array.from(downmixToMono(channels.slice(0, 2)))).toEqual([1.5, -1.5]);
    expect(downmixToMono(channels.slice(0, 1))).toBe(channels[0]);
  });
});
