// The bad-input corpus (tests/helpers/bad-inputs.ts) through the Node audio path
// (decode + analyse, the same modules the CLI uses): each input is refused with a typed
// error and its message, or analysed; each within a time bound; and afterwards the demo
// song still analyses (no state left behind by a failure).
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { analyzeFile } from '../../../web/audio/analyze-file.ts';
import { analyzeSamples, type AudioAnalysis } from '../../../web/audio/analyze.ts';
import { decodeFileToMono } from '../../../web/audio/decode-node.ts';
import { AudioAnalysisError } from '../../../web/audio/errors.ts';
import { repoRoot } from '../../helpers/browser.ts';
import { TOO_LONG, badAudioInputs, hourLongMp3, within, writeHourLongWav, type BadAudioInput } from '../../helpers/bad-inputs.ts';

let dir = '';
let corpus: BadAudioInput[] = [];

function everyValueFinite(result: AudioAnalysis): boolean {
  return result.motion.every(Number.isFinite) && result.analysis.every(Number.isFinite);
}

beforeAll(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'reliability-audio-'));
  corpus = await badAudioInputs(10);
}, 60_000);
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('the bad-audio corpus under Node', () => {
  it('refuses or analyses every entry as listed, each within 10 s, with finite features', async () => {
    for (const input of corpus) {
      const file = path.join(dir, input.name);
      writeFileSync(file, input.bytes);
      const outcome = await within(analyzeFile(file), 10_000, input.name).then(
        (result) => ({ result, error: null }),
        (error: unknown) => ({ result: null, error }),
      );
      if (input.outcome.kind === 'refused') {
        expect(outcome.error, `${input.name} (${input.about})`).toBeInstanceOf(AudioAnalysisError);
        const error = outcome.error as AudioAnalysisError;
        expect(error.code, input.name).toBe(input.outcome.code);
        expect(error.userMessage, input.name).toMatch(input.outcome.message);
        expect(error.userMessage, input.name).toContain(`"${input.name}"`);
      } else {
        expect(outcome.error, `${input.name} (${input.about})`).toBeNull();
        const result = outcome.result!;
        expect(result.motionFrames, input.name).toBeGreaterThan(0);
        expect(everyValueFinite(result), `${input.name}: features are finite`).toBe(true);
        if (input.outcome.warning) expect(result.warnings.join(' '), input.name).toMatch(input.outcome.warning);
      }
    }
    // Still usable: the demo song analyses after all of the above.
    const demo = await within(analyzeFile(path.join(repoRoot, 'public/songs/groove-120.mp3')), 20_000, 'the demo song');
    expect(Math.abs(demo.tempoBpm - 120)).toBeLessThan(2);
  }, 120_000);

  it('60-minute WAV and MP3 files are refused as too long from their headers, in under 5 s', async () => {
    const wav = path.join(dir, 'hour.wav');
    writeHourLongWav(wav, 60);
    const mp3 = path.join(dir, 'hour.mp3');
    writeFileSync(mp3, await hourLongMp3(60));
    for (const file of [wav, mp3]) {
      const error = await within(decodeFileToMono(file), 5_000, path.basename(file)).catch((e: unknown) => e);
      expect(error, file).toBeInstanceOf(AudioAnalysisError);
      expect((error as AudioAnalysisError).code).toBe('too-long');
      expect((error as AudioAnalysisError).userMessage).toMatch(TOO_LONG);
    }
  }, 30_000);

  it.each([
    ['+Infinity at 22050 Hz', Infinity, 22050],
    ['−Infinity at 22050 Hz', -Infinity, 22050],
    ['+Infinity at 44100 Hz', Infinity, 44100],
  ])('refuses samples that are %s (they would make every feature NaN)', async (_label, value, rate) => {
    const samples = new Float32Array(rate * 3);
    for (let i = 0; i < samples.length; i += 100) samples[i] = value;
    const error = await analyzeSamples(samples, rate).catch((e: unknown) => e);
    expect(error).toBeInstanceOf(AudioAnalysisError);
    expect((error as AudioAnalysisError).code).toBe('corrupt');
  });
});
