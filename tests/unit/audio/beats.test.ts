// Beat quality on the project's synthesized songs (exact ground truth): F ≥ 0.95 at ±70 ms
// and tempo within 2%, including the abrupt tempo change; decoded from the shipped MP3s.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { analyzeFile } from '../../../web/audio/analyze-file.ts';
import { analyzeSamples, type AudioAnalysis } from '../../../web/audio/analyze.ts';
import { parseBeatsFile, projectSong, renderSong, PROJECT_SONGS } from '../../../scripts/songs/index.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { beatFMeasure, medianOffsetSeconds } from './beat-metrics.ts';

const songsDir = path.join(repoRoot, 'public', 'songs');

/** The tempo our analysis reports at time t (from its tempo segments). */
function tempoAt(result: AudioAnalysis, timeSeconds: number): number {
  let bpm = result.tempoSegments[0].bpm;
  for (const s of result.tempoSegments) if (s.startSeconds <= timeSeconds) bpm = s.bpm;
  return bpm;
}

describe.each(PROJECT_SONGS.map((s) => s.name))('beats of %s.mp3', (name) => {
  it('F ≥ 0.95 at ±70 ms and tempo within 2% of every tempo segment', async () => {
    const truth = parseBeatsFile(JSON.parse(readFileSync(path.join(songsDir, `${name}.beats.json`), 'utf8')), name);
    const progress: { stage: string; fraction: number }[] = [];
    const result = await analyzeFile(path.join(songsDir, truth.audioFile), { onProgress: (p) => progress.push(p) });
    expect(new Set(progress.map((p) => p.stage))).toEqual(new Set(['decode', 'spectrum', 'tempo', 'beats']));
    expect(progress.every((p, i) => i === 0 || p.fraction >= progress[i - 1].fraction)).toBe(true);
    expect(progress.at(-1)?.fraction).toBe(1);
    const f = beatFMeasure(result.beatTimesSeconds, truth.beatTimesSeconds);
    const offsetMs = 1000 * medianOffsetSeconds(result.beatTimesSeconds, truth.beatTimesSeconds);
    console.info(`${name}: F=${f.toFixed(3)} beats ${result.beatTimesSeconds.length}/${truth.beatTimesSeconds.length}, median offset ${offsetMs.toFixed(0)} ms, tempo ${result.tempoSegments.map((s) => `${s.bpm.toFixed(2)}@${s.startSeconds.toFixed(1)}s`).join(' ')}`);
    expect(f).toBeGreaterThanOrEqual(0.95);
    expect(result.durationSeconds).toBeCloseTo(truth.durationSeconds, 2);
    const segments = truth.bpmSegments;
    for (let s = 0; s < segments.length; s++) {
      const end = s + 1 < segments.length ? segments[s + 1].startSeconds : truth.durationSeconds;
      // Judge each true segment away from its edges (the 8 s tempogram straddles a change).
      for (const t of [segments[s].startSeconds + 0.75 * (end - segments[s].startSeconds)]) {
        const error = Math.abs(tempoAt(result, t) - segments[s].bpm) / segments[s].bpm;
        expect(error, `tempo at ${t.toFixed(1)} s`).toBeLessThan(0.02);
      }
    }
    if (segments.length === 1) expect(Math.abs(result.tempoBpm - segments[0].bpm) / segments[0].bpm).toBeLessThan(0.02);
    // As many tempo segments as the truth, each change found within a second.
    expect(result.tempoSegments.length).toBe(segments.length);
    for (let s = 1; s < segments.length; s++) expect(Math.abs(result.tempoSegments[s].startSeconds - segments[s].startSeconds)).toBeLessThan(1);
  });
});

describe('beats across sample rates and channel counts (in-memory renders)', () => {
  it.each([
    [8000, 1],
    [16000, 2],
    [48000, 2],
    [96000, 1],
    [192000, 2],
  ] as const)('%i Hz, %i channel(s): F ≥ 0.95, tempo within 2%', async (sampleRateHz, channelCount) => {
    const song = renderSong({ ...projectSong('groove-120'), durationSeconds: 12, sampleRateHz, channelCount });
    const result = await analyzeSamples(song.channels, song.sampleRateHz);
    expect(beatFMeasure(result.beatTimesSeconds, song.beatTimesSeconds)).toBeGreaterThanOrEqual(0.95);
    expect(Math.abs(result.tempoBpm - 120) / 120).toBeLessThan(0.02);
  });
});
