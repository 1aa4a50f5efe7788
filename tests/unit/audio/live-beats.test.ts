// The live tempo and beat estimate, fed causally chunk by chunk as a microphone would:
// its committed beats (each predicted before its moment was heard) against the
// whole-song beats of the same audio, a tempo jump, and silence in the middle.
import { describe, expect, it } from 'vitest';
import { analyzeMono } from '../../../web/audio/analyze.ts';
import { ANALYSIS_SAMPLE_RATE_HZ } from '../../../web/audio/constants.ts';
import { LiveFeatures } from '../../../web/audio/live-features.ts';
import { LiveBeatTracker, provisionalTempo, type LiveBeatState } from '../../../web/audio/live-beats.ts';
import { resample } from '../../../web/audio/resample.ts';
import { projectSong, renderSong } from '../../../scripts/songs/index.ts';
import { beatFMeasure } from './beat-metrics.ts';

const RATE = ANALYSIS_SAMPLE_RATE_HZ;

function render(name: string, seconds: number): { samples: Float32Array; beats: Float64Array } {
  const song = renderSong({ ...projectSong(name), durationSeconds: seconds, sampleRateHz: 44100, channelCount: 1 });
  return { samples: resample(song.channels[0], song.sampleRateHz, RATE), beats: Float64Array.from(song.beatTimesSeconds) };
}

/** Runs the live path over `samples` in 2048-sample chunks; the state after every update. */
function listen(samples: Float32Array): { tracker: LiveBeatTracker; states: LiveBeatState[] } {
  const features = new LiveFeatures();
  const tracker = new LiveBeatTracker();
  const states: LiveBeatState[] = [];
  for (let i = 0; i < samples.length; i += 2048) {
    const batch = features.push(samples.subarray(i, Math.min(samples.length, i + 2048)));
    const state = tracker.push(batch.onsetMedian, batch.levelDb);
    if (state) states.push(state);
  }
  return { tracker, states };
}

const after = (beats: ArrayLike<number>, t: number, until = Infinity): number[] => Array.from(beats).filter((b) => b >= t && b < until);

describe('live beats', () => {
  it.each(['groove-120', 'waltz-90'])('%s: committed beats agree with the whole-song beats after 8 s (F ≥ 0.9)', async (name) => {
    const { samples } = render(name, 30);
    const offline = await analyzeMono(samples, samples.length / RATE);
    const { tracker, states } = listen(samples);
    const live = tracker.committedBeatsSeconds;
    const f = beatFMeasure(after(live, 8, 29), after(offline.beatTimesSeconds, 8, 29));
    const firstDancing = states.find((s) => s.mode === 'dancing');
    console.info(`${name}: live F=${f.toFixed(3)} (${after(live, 8).length} beats), dancing from ${firstDancing?.nowSeconds.toFixed(2)} s, tempo ${states.at(-1)?.tempoBpm.toFixed(1)}`);
    expect(f).toBeGreaterThanOrEqual(0.9);
    // The music starts at 0.5 s: a tempo within 3 s of it.
    expect(firstDancing?.nowSeconds).toBeLessThan(3.5);
    expect(Math.abs((states.at(-1)?.tempoBpm ?? 0) - offline.tempoBpm) / offline.tempoBpm).toBeLessThan(0.03);
  });

  it('tempo-jump: the live tempo follows 96 → 132 BPM within 6 s and the beats keep agreeing', async () => {
    const { samples, beats: truth } = render('tempo-jump', 30.5);
    const offline = await analyzeMono(samples, samples.length / RATE);
    const { tracker, states } = listen(samples);
    const changeSeconds = 15.5;
    const followed = states.find((s) => s.nowSeconds > changeSeconds && Math.abs(s.tempoBpm - 132) / 132 < 0.03);
    console.info(`tempo-jump: 132 BPM from ${followed?.nowSeconds.toFixed(2)} s`);
    expect(followed?.nowSeconds).toBeLessThan(changeSeconds + 6);
    // After following, it stays.
    expect(states.filter((s) => s.nowSeconds > changeSeconds + 6).every((s) => Math.abs(s.tempoBpm - 132) / 132 < 0.03)).toBe(true);
    const live = tracker.committedBeatsSeconds;
    expect(beatFMeasure(after(live, 8, changeSeconds), after(offline.beatTimesSeconds, 8, changeSeconds))).toBeGreaterThanOrEqual(0.9);
    expect(beatFMeasure(after(live, changeSeconds + 6, 30), after(truth, changeSeconds + 6, 30))).toBeGreaterThanOrEqual(0.9);
  });

  it('silence in the middle: idle within 1.5 s, dancing again within 4 s of the music returning', () => {
    const { samples: music } = render('groove-120', 12);
    const samples = new Float32Array(music.length * 2 + 6 * RATE);
    samples.set(music, 0);
    samples.set(music, music.length + 6 * RATE);
    const silenceStart = music.length / RATE;
    const musicBack = silenceStart + 6 + 0.5; // the render starts with 0.5 s of lead-in
    const { tracker, states } = listen(samples);
    const idle = states.find((s) => s.nowSeconds > silenceStart && s.mode === 'idle');
    expect(idle?.nowSeconds).toBeLessThan(silenceStart + 1.5);
    expect(states.filter((s) => s.nowSeconds > silenceStart + 1.5 && s.nowSeconds < musicBack).every((s) => s.mode === 'idle' && s.nextBeatsSeconds.length === 0)).toBe(true);
    expect(after(tracker.committedBeatsSeconds, silenceStart + 1.5, musicBack)).toEqual([]);
    const again = states.find((s) => s.nowSeconds > musicBack && s.mode === 'dancing');
    console.info(`silence: idle at ${idle?.nowSeconds.toFixed(2)} s (silence from ${silenceStart.toFixed(2)}), dancing again at ${again?.nowSeconds.toFixed(2)} s (music from ${musicBack.toFixed(2)})`);
    expect(again?.nowSeconds).toBeLessThan(musicBack + 4);
  });

  it.each(['groove-120', 'waltz-90', 'tempo-jump'])('%s: a provisional tempo within 1.6 s of the music, within 2 percent of the whole-song tempo, refined by 8 s', async (name) => {
    const { samples } = render(name, 12);
    const offline = await analyzeMono(samples.subarray(0, Math.round(12 * RATE)), 12);
    const { states } = listen(samples);
    const first = states.find((s) => s.mode === 'dancing');
    console.info(`${name}: provisional ${first?.tempoBpm.toFixed(1)} BPM at ${first?.nowSeconds.toFixed(2)} s (whole song ${offline.tempoBpm.toFixed(1)})`);
    // The music starts at 0.5 s.
    expect(first?.nowSeconds).toBeLessThan(2.1);
    expect(Math.abs(first!.tempoBpm / offline.tempoBpm - 1)).toBeLessThan(0.02);
    expect(first!.nextBeatsSeconds.length).toBeGreaterThan(2);
    const late = states.filter((s) => s.nowSeconds > 8);
    expect(late.every((s) => Math.abs(s.tempoBpm / offline.tempoBpm - 1) < 0.03)).toBe(true);
  });

  it('provisional tempo: none without a clear periodicity (silence, a constant, too short)', () => {
    expect(provisionalTempo(new Float32Array(60))).toBe(0);
    expect(provisionalTempo(new Float32Array(60).fill(0.5))).toBe(0);
    expect(provisionalTempo(Float32Array.from({ length: 20 }, (_, i) => (i % 10 === 0 ? 1 : 0)))).toBe(0);
    // Clicks every 21.5 frames (120 BPM), 2 s of them: 120 BPM within 3%.
    const clicks = Float32Array.from({ length: 86 }, (_, i) => (Math.abs(((i + 0.5) % 21.533) - 0.5) < 0.75 ? 1 : 0));
    expect(Math.abs(provisionalTempo(clicks) / 120 - 1)).toBeLessThan(0.03);
  });
});
