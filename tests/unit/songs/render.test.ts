import { describe, expect, test } from 'vitest';
import { longSong, projectSong, renderSong, type SongDescription } from '../../../scripts/songs/index.ts';
import { detectOnsets, nearestDistances } from './signal.ts';

const KICK_TOLERANCE_SECONDS = 0.002;

function kickTimes(song: ReturnType<typeof renderSong>): number[] {
  return song.notes.filter((n) => n.instrument === 'kick').map((n) => n.timeSeconds);
}

describe('rendered songs', () => {
  test.each(['groove-120', 'tempo-jump'])('%s: a kick sounds on every listed beat, within 2 ms, and nowhere else', (name) => {
    const song = renderSong(projectSong(name), { stems: true });
    const onsets = detectOnsets(song.stems!.kick, song.sampleRateHz);
    expect(onsets.length).toBe(song.beatTimesSeconds.length);
    for (const d of nearestDistances(song.beatTimesSeconds, onsets)) expect(d).toBeLessThan(KICK_TOLERANCE_SECONDS);
  });

  test('waltz-90: kicks on the downbeats only, and the full drum kit marks every beat', () => {
    const song = renderSong(projectSong('waltz-90'), { stems: true });
    expect(song.bpmSegments[0].beatsPerBar).toBe(3);
    const kicks = detectOnsets(song.stems!.kick, song.sampleRateHz);
    expect(kicks.length).toBe(song.downbeatTimesSeconds.length);
    for (const d of nearestDistances(song.downbeatTimesSeconds, kicks)) expect(d).toBeLessThan(KICK_TOLERANCE_SECONDS);
    const hats = detectOnsets(song.stems!.drums, song.sampleRateHz);
    for (const d of nearestDistances(song.beatTimesSeconds, hats)) expect(d).toBeLessThan(KICK_TOLERANCE_SECONDS);
    expect(song.downbeatTimesSeconds.length * 3).toBe(song.beatTimesSeconds.length);
  });

  test('tempo-jump: beat intervals are 60/96 s up to beat 24 and 60/132 s after it', () => {
    const song = renderSong(projectSong('tempo-jump'), { stems: true });
    expect(song.bpmSegments.map((s) => [s.startBeat, s.bpm])).toEqual([
      [0, 96],
      [24, 132],
    ]);
    // Intervals measured from the rendered kicks, not from the listed times.
    const onsets = detectOnsets(song.stems!.kick, song.sampleRateHz);
    const intervals = onsets.slice(1).map((t, i) => t - onsets[i]);
    intervals.forEach((interval, i) => {
      const expected = i < 24 ? 60 / 96 : 60 / 132;
      expect(Math.abs(interval - expected)).toBeLessThan(KICK_TOLERANCE_SECONDS);
    });
    expect(onsets[24]).toBeCloseTo(song.bpmSegments[1].startSeconds, 2);
  });

  test('renders are deterministic and the seed matters', () => {
    const description: SongDescription = { ...projectSong('groove-120'), durationSeconds: 4 };
    const a = renderSong(description);
    const b = renderSong(description);
    expect(Buffer.from(a.channels[0].buffer).equals(Buffer.from(b.channels[0].buffer))).toBe(true);
    expect(Buffer.from(a.channels[1].buffer).equals(Buffer.from(b.channels[1].buffer))).toBe(true);
    const other = renderSong({ ...description, seed: description.seed + 1 });
    expect(Buffer.from(a.channels[0].buffer).equals(Buffer.from(other.channels[0].buffer))).toBe(false);
    expect(Array.from(other.beatTimesSeconds)).toEqual(Array.from(a.beatTimesSeconds));
  });

  test('the mix is stereo, peaks at −1 dBFS, and is music: bass and chords carry the key', () => {
    const song = renderSong({ ...projectSong('groove-120'), durationSeconds: 8 }, { stems: true });
    expect(song.channels).toHaveLength(2);
    expect(song.channels[0].length).toBe(8 * 44100);
    const peak = Math.max(...song.channels.map((c) => c.reduce((m, x) => Math.max(m, Math.abs(x)), 0)));
    expect(peak).toBeCloseTo(0.89, 3);
    const left = song.channels[0];
    const right = song.channels[1];
    let difference = 0;
    for (let n = 0; n < left.length; n++) difference += Math.abs(left[n] - right[n]);
    expect(difference / left.length).toBeGreaterThan(1e-3);
    const rms = (x: Float32Array): number => Math.sqrt(x.reduce((a, v) => a + v * v, 0) / x.length);
    const stems = song.stems!;
    for (const stem of [stems.bass, stems.chords, stems.arp, stems.drums]) expect(rms(stem)).toBeGreaterThan(0.1 * rms(stems.kick));
    // Every pitched note belongs to A natural minor (the song's key).
    const aMinor = new Set([9, 11, 0, 2, 4, 5, 7]);
    for (const note of song.notes) if (note.instrument !== 'kick' && note.midi > 0) expect(aMinor.has(note.midi % 12)).toBe(true);
  });

  test('any rate and channel count; a 5-minute mono render takes well under real time', () => {
    const mono = renderSong({ ...projectSong('waltz-90'), durationSeconds: 2, sampleRateHz: 8000, channelCount: 1 });
    expect(mono.channels).toHaveLength(1);
    expect(mono.channels[0].length).toBe(16000);
    const started = performance.now();
    const long = renderSong(longSong(300, { sampleRateHz: 22050, channelCount: 1 }));
    const seconds = (performance.now() - started) / 1000;
    expect(long.channels[0].length).toBe(300 * 22050);
    expect(long.beatTimesSeconds.length).toBe(Math.ceil((300 - 0.5) / 0.5));
    expect(seconds).toBeLessThan(30); // ≈ 0.8 s here; the bound only catches a pathological slowdown
  });

  test('bad descriptions are refused with a message that says what to give', () => {
    const base = projectSong('groove-120');
    expect(() => renderSong({ ...base, sampleRateHz: 4000 })).toThrow(/sampleRateHz must be an integer 8000..192000/);
    expect(() => renderSong({ ...base, durationSeconds: -1 })).toThrow(/durationSeconds/);
    expect(() => renderSong({ ...base, progression: [] })).toThrow(/progression is empty/);
    expect(() => renderSong({ ...base, progression: [8] })).toThrow(/degree must be an integer 1..7/);
    expect(() => projectSong('nope')).toThrow(/choose one of: waltz-90, groove-120, tempo-jump/);
  });
});
