// The onset envelopes and the tempogram computed as the frames arrive (onset.ts
// OnsetStrength, tempo.ts TempogramStream) equal the whole-song computation bit for bit,
// also where a louder bin late in the song raises the floor that the values computed
// before it used (those are redone at the end). The reference here is the whole-song onset
// code as it was before it became incremental (kept verbatim below), and the tempogram of
// the finished envelope computed at once.
import { describe, expect, test } from 'vitest';
import { FRAME_SIZE, ONSET_MEL_BANDS, SPECTRUM_BINS } from '../../../web/audio/constants.ts';
import { AMIN, ONSET_LAG, ONSET_SHIFT, OnsetStrength, TOP_DB, evenMedian } from '../../../web/audio/onset.ts';
import { PowerSpectra } from '../../../web/audio/spectrum.ts';
import { TempogramStream, estimateTempo } from '../../../web/audio/tempo.ts';
import { MonoFeatureStream, analyzeMono } from '../../../web/audio/analyze.ts';
import { ANALYSIS_SAMPLE_RATE_HZ } from '../../../web/audio/constants.ts';
import { longSong, projectSong, renderSong } from '../../../scripts/songs/index.ts';
import { downmixToMono, resample } from '../../../web/audio/resample.ts';

/** The whole-song onset envelopes before this change (onset.ts, 18 December), from (frames, 128) mel power. */
function referenceEnvelopes(melPower: Float32Array, frames: number): { mean: Float32Array; median: Float32Array } {
  const db = melPower.slice();
  let maxDb = -Infinity;
  for (let i = 0; i < db.length; i++) {
    const v = 10 * Math.log10(Math.max(AMIN, db[i]));
    db[i] = v;
    if (v > maxDb) maxDb = v;
  }
  const floorDb = maxDb - TOP_DB;
  for (let i = 0; i < db.length; i++) if (db[i] < floorDb) db[i] = floorDb;
  const mean = new Float32Array(frames);
  const median = new Float32Array(frames);
  const flux = new Float64Array(ONSET_MEL_BANDS);
  for (let t = ONSET_SHIFT; t < frames; t++) {
    const current = (t - ONSET_SHIFT + ONSET_LAG) * ONSET_MEL_BANDS;
    const previous = (t - ONSET_SHIFT) * ONSET_MEL_BANDS;
    let sum = 0;
    for (let b = 0; b < ONSET_MEL_BANDS; b++) {
      const d = db[current + b] - db[previous + b];
      const positive = d > 0 ? d : 0;
      flux[b] = positive;
      sum += positive;
    }
    mean[t] = sum / ONSET_MEL_BANDS;
    median[t] = evenMedian(flux);
  }
  return { mean, median };
}

function bytesEqual(a: ArrayBufferView, b: ArrayBufferView): boolean {
  return Buffer.from(a.buffer, a.byteOffset, a.byteLength).equals(Buffer.from(b.buffer, b.byteOffset, b.byteLength));
}

/** Signals at 22 050 Hz that move the floor late: a quiet start, digital silence, a loud end. */
function signals(): Record<string, Float32Array> {
  const groove = renderSong(longSong(40, { sampleRateHz: ANALYSIS_SAMPLE_RATE_HZ }));
  const base = downmixToMono(groove.channels).slice();
  const quietThenLoud = base.slice();
  // −60 dB for the first 30 s, then the song at full level: the loudest bin comes late.
  for (let i = 0; i < 30 * ANALYSIS_SAMPLE_RATE_HZ; i++) quietThenLoud[i] *= 1e-3;
  const silences = base.slice();
  // Digital silence at the start and for 2 s in the middle.
  silences.fill(0, 0, 3 * ANALYSIS_SAMPLE_RATE_HZ);
  silences.fill(0, 20 * ANALYSIS_SAMPLE_RATE_HZ, 22 * ANALYSIS_SAMPLE_RATE_HZ);
  const jump = renderSong(projectSong('tempo-jump'));
  return { groove: base, quietThenLoud, silences, tempoJump: resample(downmixToMono(jump.channels), jump.sampleRateHz, ANALYSIS_SAMPLE_RATE_HZ) };
}

describe('onset envelopes and tempogram as the frames arrive', () => {
  const cases = signals();

  for (const [name, samples] of Object.entries(cases)) {
    test(`${name}: the envelopes of the whole-song computation, and its tempogram, bit for bit`, () => {
      const spectra = new PowerSpectra(samples);
      const frames = spectra.frameCount;
      const power = new Float64Array(SPECTRUM_BINS);
      const melPower = new Float32Array(frames * ONSET_MEL_BANDS);
      const onset = new OnsetStrength(frames);
      const tempogram = new TempogramStream(frames);
      // Frames in uneven bursts, the tempogram advanced after each.
      let burst = 1;
      for (let t = 0; t < frames; t++) {
        spectra.read(t, power);
        onset.melPower(power, melPower, t * ONSET_MEL_BANDS);
        onset.addFrame(t, power);
        if (t % burst === 0) {
          tempogram.advance(onset.median, onset.envelopesComputed);
          burst = (burst * 7 + 3) % 97 + 1;
        }
      }
      const got = onset.finish();
      const want = referenceEnvelopes(melPower, frames);
      expect(bytesEqual(got.mean, want.mean), 'mean envelope').toBe(true);
      expect(bytesEqual(got.median, want.median), 'median envelope').toBe(true);
      if (name === 'quietThenLoud' || name === 'silences') expect(got.changed.length, 'values redone at the end').toBeGreaterThan(0);
      const streamed = tempogram.finish(got.median, got.changed);
      const whole = estimateTempo(want.median);
      expect(streamed.globalBpm).toBe(whole.globalBpm);
      expect(streamed.globalBpm).toBeGreaterThan(0);
      expect(bytesEqual(streamed.localLags, whole.localLags), 'local lags').toBe(true);
      expect(bytesEqual(streamed.localProfiles, whole.localProfiles), 'local profiles').toBe(true);
    });
  }

  test('the analysis fed in pieces (frames computed as they come) equals the analysis of the whole signal', async () => {
    const samples = cases.quietThenLoud;
    const want = await analyzeMono(samples, samples.length / ANALYSIS_SAMPLE_RATE_HZ);
    const stream = new MonoFeatureStream(samples.length, samples.length / ANALYSIS_SAMPLE_RATE_HZ);
    for (let start = 0, k = 0; start < samples.length; k++) {
      const end = Math.min(samples.length, start + FRAME_SIZE * (1 + (k * 13) % 50));
      stream.append(samples.subarray(start, end));
      stream.computeFrames();
      start = end;
    }
    const got = stream.finish();
    expect(got.tempoBpm).toBe(want.tempoBpm);
    expect(Array.from(got.beatFrames)).toEqual(Array.from(want.beatFrames));
    expect(bytesEqual(got.analysis, want.analysis)).toBe(true);
    expect(bytesEqual(got.motion, want.motion)).toBe(true);
  });
});
