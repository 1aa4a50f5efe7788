// The live (incremental, causal) features against the whole-song analysis of the same
// samples: every row equal within float tolerance, whatever the chunk sizes, with the one
// documented difference (onset strength's 80 dB floor follows the loudest bin so far).
import { describe, expect, it } from 'vitest';
import { analyzeMono } from '../../../web/audio/analyze.ts';
import { ANALYSIS_SAMPLE_RATE_HZ, FEATURE_DIM, FRAME_SIZE, HOP } from '../../../web/audio/constants.ts';
import { LiveFeatures, type LiveFeatureBatch } from '../../../web/audio/live-features.ts';
import { resample } from '../../../web/audio/resample.ts';
import { projectSong, renderSong } from '../../../scripts/songs/index.ts';
import { mulberry32 } from '../../../scripts/songs/prng.ts';

function mono22050(name: string, seconds: number): Float32Array {
  const song = renderSong({ ...projectSong(name), durationSeconds: seconds, sampleRateHz: 44100, channelCount: 1 });
  return resample(song.channels[0], song.sampleRateHz, ANALYSIS_SAMPLE_RATE_HZ);
}

interface Collected {
  analysis: Float32Array;
  motion: Float32Array;
  onset: Float32Array;
  maxHeld: number;
  onsetFloorFrame: number;
}

/** Feeds `samples` in chunks of random sizes (1..maxChunk) and collects every batch in order. */
function runLive(samples: Float32Array, maxChunk: number, seed: number): Collected {
  const live = new LiveFeatures();
  const rand = mulberry32(seed);
  const batches: LiveFeatureBatch[] = [];
  let maxHeld = 0;
  for (let i = 0; i < samples.length; ) {
    const n = Math.min(samples.length - i, 1 + Math.floor(rand() * maxChunk));
    batches.push(live.push(samples.subarray(i, i + n)));
    maxHeld = Math.max(maxHeld, live.samplesHeld);
    i += n;
  }
  batches.push(live.flush());
  const join = (pick: (b: LiveFeatureBatch) => Float32Array, first: (b: LiveFeatureBatch) => number, width: number): Float32Array => {
    const total = batches.reduce((a, b) => a + pick(b).length, 0);
    const out = new Float32Array(total);
    let at = 0;
    for (const b of batches) {
      expect(first(b) * width).toBe(at); // batches continue one another, nothing skipped or repeated
      out.set(pick(b), at);
      at += pick(b).length;
    }
    return out;
  };
  return {
    analysis: join((b) => b.analysis, (b) => b.firstAnalysisFrame, FEATURE_DIM),
    motion: join((b) => b.motion, (b) => b.firstMotionFrame, FEATURE_DIM),
    onset: join((b) => b.onsetMedian, (b) => b.firstEnvelopeFrame, 1),
    maxHeld,
    onsetFloorFrame: live.onsetFloorFrame,
  };
}

function maxDifference(a: Float32Array, b: Float32Array, columns: (d: number) => boolean, fromRow = 0): number {
  let worst = 0;
  for (let i = fromRow * FEATURE_DIM; i < a.length; i++) if (columns(i % FEATURE_DIM)) worst = Math.max(worst, Math.abs(a[i] - b[i]));
  return worst;
}

describe('live features equal the whole-song features of the same samples', () => {
  it.each([
    ['groove-120', 12, 700],
    ['tempo-jump', 20, 4096],
    ['waltz-90', 9, 128],
  ] as const)('%s, %i s, chunks up to %i samples', async (name, seconds, maxChunk) => {
    const samples = mono22050(name, seconds);
    const offline = await analyzeMono(samples, samples.length / ANALYSIS_SAMPLE_RATE_HZ);
    const live = runLive(samples, maxChunk, seconds);
    expect(live.analysis.length).toBe(offline.analysis.length);
    expect(live.motion.length).toBe(offline.motion.length);
    // MFCC, Δ, ΔΔ and CENS: every frame, float tolerance (float32 storage of values up to ~600).
    expect(maxDifference(live.analysis, offline.analysis, (d) => d < 20)).toBeLessThan(2e-3);
    expect(maxDifference(live.analysis, offline.analysis, (d) => d >= 20 && d < 72)).toBeLessThan(1e-4);
    // Onset strength: equal from the frame where the song's loudest mel bin has been heard.
    const onsetDims = (d: number): boolean => d === 72;
    const settled = live.onsetFloorFrame;
    console.info(`${name}: onset floors agree from frame ${settled} of ${offline.analysisFrames}`);
    expect(maxDifference(live.analysis, offline.analysis, onsetDims, settled)).toBeLessThan(1e-4);
    // Pooled motion rows: mean of equal rows.
    expect(maxDifference(live.motion, offline.motion, (d) => d < 72)).toBeLessThan(2e-3);
    // Only the rolling buffer is held: a spectrum's reach plus one chunk, never the song.
    expect(live.maxHeld).toBeLessThanOrEqual(2 * (FRAME_SIZE + HOP + maxChunk));
  });
});
