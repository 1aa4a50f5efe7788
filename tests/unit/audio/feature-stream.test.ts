// MonoFeatureStream is analyzeMono fed piece by piece (the feature worker's way): whatever
// the chunking, and whether the frames are computed as the pieces come or at the end, the
// features, tempo and beats are bit-identical to analyzeSamples'.
import { describe, expect, it } from 'vitest';
import {
  MonoFeatureStream,
  analysisSampleCount,
  analyzeSamples,
  checkAnalysisInput,
  resampleToAnalysisRate,
  type AudioAnalysis,
} from '../../../web/audio/analyze.ts';
import { ANALYSIS_SAMPLE_RATE_HZ } from '../../../web/audio/constants.ts';
import { projectSong, renderSong } from '../../../scripts/songs/index.ts';

function expectIdentical(got: AudioAnalysis, want: AudioAnalysis): void {
  expect(got.analysisFrames).toBe(want.analysisFrames);
  expect(got.motionFrames).toBe(want.motionFrames);
  expect(got.durationSeconds).toBe(want.durationSeconds);
  expect(got.tempoBpm).toBe(want.tempoBpm);
  expect(got.tempoSegments).toEqual(want.tempoSegments);
  expect(Array.from(got.beatFrames)).toEqual(Array.from(want.beatFrames));
  expect(got.warnings).toEqual(want.warnings);
  // Byte for byte (NaN-safe, and -0 vs 0 would show).
  expect(Buffer.from(got.analysis.buffer, got.analysis.byteOffset, got.analysis.byteLength).equals(
    Buffer.from(want.analysis.buffer, want.analysis.byteOffset, want.analysis.byteLength))).toBe(true);
  expect(Buffer.from(got.motion.buffer, got.motion.byteOffset, got.motion.byteLength).equals(
    Buffer.from(want.motion.buffer, want.motion.byteOffset, want.motion.byteLength))).toBe(true);
}

/** Resampled pieces as the analysis worker sends them, then re-cut into pieces of `sizes` (cycled). */
async function pieces(channels: Float32Array[], rate: number, sizes: number[]): Promise<Float32Array[]> {
  const parts: Float32Array[] = [];
  await resampleToAnalysisRate(channels, rate, {}, () => undefined, (c) => parts.push(c));
  const whole = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) {
    whole.set(p, at);
    at += p.length;
  }
  if (sizes.length === 0) return parts;
  const out: Float32Array[] = [];
  for (let start = 0, k = 0; start < whole.length; k++) {
    const end = Math.min(whole.length, start + sizes[k % sizes.length]);
    out.push(whole.slice(start, end));
    start = end;
  }
  return out;
}

describe('MonoFeatureStream', () => {
  const song = renderSong(projectSong('tempo-jump'));
  const rate = song.sampleRateHz;

  it('gives analyzeSamples\' result bit for bit, the resampler\'s pieces computed as they come', async () => {
    expect(rate).not.toBe(ANALYSIS_SAMPLE_RATE_HZ);
    const want = await analyzeSamples(song.channels, rate);
    const duration = checkAnalysisInput(song.channels, rate);
    const total = analysisSampleCount(song.channels[0].length, rate);
    const parts = await pieces(song.channels, rate, []);
    expect(parts.length).toBeGreaterThan(3);
    expect(parts.reduce((n, p) => n + p.length, 0)).toBe(total);
    const stream = new MonoFeatureStream(total, duration);
    const progress: number[] = [];
    for (const p of parts) {
      stream.append(p);
      stream.computeFrames();
      progress.push(stream.framesComputed);
    }
    // Frames were computed while samples were still missing: the work overlaps the resampling.
    expect(progress[0]).toBeGreaterThan(0);
    expect(progress.at(-2)).toBeLessThan(stream.frameCount);
    expectIdentical(stream.finish(), want);
  });

  it('is the same for odd piece sizes (a piece of 1 sample, pieces that end mid-frame) and for frames left to the end', async () => {
    const want = await analyzeSamples(song.channels, rate);
    const duration = checkAnalysisInput(song.channels, rate);
    const total = analysisSampleCount(song.channels[0].length, rate);
    for (const [sizes, eager] of [[[1, 777, 5000, 1536, 100003], true], [[65536], false]] as const) {
      const stream = new MonoFeatureStream(total, duration);
      for (const p of await pieces(song.channels, rate, [...sizes])) {
        stream.append(p);
        if (eager) stream.computeFrames(3);
      }
      expectIdentical(stream.finish(), want);
    }
  });

  it('refuses more samples than announced, an early finish, and NaN samples (the corrupt-audio error)', () => {
    const stream = new MonoFeatureStream(44100, 2);
    expect(() => stream.finish()).toThrow(/finish with 0 of 44100/);
    expect(() => stream.append(new Float32Array(44101))).toThrow(/more samples than the 44100 announced/);
    const bad = new Float32Array(1000);
    bad[10] = Number.NaN;
    expect(() => stream.append(bad)).toThrow(expect.objectContaining({ code: 'corrupt' }));
    expect(() => new MonoFeatureStream(100, 0.2)).toThrow(expect.objectContaining({ code: 'too-short' }));
  });
});
