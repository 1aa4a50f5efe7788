// The bad-input corpus (tests/helpers/bad-inputs.ts) through the Node audio path
// (decode + analyse, the same modules the CLI uses): each input is refused with a typed
// error and its message, or analysed; each within a time bound; and afterwards the demo
// song still analyses (no state left behind by a failure).
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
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
    const seen: string[] = [];
    for (const input of corpus) {
      const file = path.join(dir, input.name);
      writeFileSync(file, input.bytes);
      const outcome = await within(analyzeFile(file), 10_000, input.name).then(
        (result) => ({ result, error: null }),
        (error: unknown) => ({ result: null, error }),
      );
      const { outcome: expected } = input;
      const what = `${input.name} (${input.about})`;
      // A damaged file may be refused or analysed; the others exactly as listed.
      const refusal = expected.kind === 'refused' || (expected.kind === 'refused-or-analysed' && outcome.error !== null) ? expected : null;
      if (refusal) {
        expect(outcome.error, what).toBeInstanceOf(AudioAnalysisError);
        const error = outcome.error as AudioAnalysisError;
        expect(error.code, input.name).toBe(refusal.code);
        expect(error.userMessage, input.name).toMatch(refusal.message);
        expect(error.userMessage, input.name).toContain(`"${input.name}"`);
      } else {
        expect(outcome.error, what).toBeNull();
        const result = outcome.result!;
        expect(result.motionFrames, input.name).toBeGreaterThan(0);
        expect(everyValueFinite(result), `${input.name}: features are finite`).toBe(true);
        if (expected.kind !== 'refused' && expected.warning) expect(result.warnings.join(' '), input.name).toMatch(expected.warning);
        if (expected.kind === 'refused-or-analysed') expect(Math.abs(result.tempoBpm - expected.tempoBpm), `${input.name}: tempo ${result.tempoBpm}`).toBeLessThan(3);
      }
      seen.push(`${input.name}: ${outcome.error instanceof AudioAnalysisError ? outcome.error.userMessage : `analysed, ${outcome.result?.durationSeconds.toFixed(1)} s, ${outcome.result?.warnings.join(' ')}`}`);
    }
    console.info(`[reliability] bad songs under Node:\n  ${seen.join('\n  ')}`);
    // Still usable: the demo song analyses after all of the above.
    const demo = await within(analyzeFile(path.join(repoRoot, 'public/songs/groove-120.mp3')), 20_000, 'the demo song');
    expect(Math.abs(demo.tempoBpm - 120)).toBeLessThan(2);
  }, 120_000);

  it("the decoders' console lines are summarised in the message, not printed one by one", async () => {
    const printed: string[] = [];
    const spies = (['error', 'warn', 'log', 'info'] as const).map((method) =>
      vi.spyOn(console, method).mockImplementation((...args: unknown[]) => void printed.push(args.map(String).join(' '))),
    );
    try {
      for (const name of ['sync-noise.mp3', 'damaged-fifth.mp3']) writeFileSync(path.join(dir, name), corpus.find((c) => c.name === name)!.bytes);
      const refused = await analyzeFile(path.join(dir, 'sync-noise.mp3')).catch((e: unknown) => e);
      expect(refused).toBeInstanceOf(AudioAnalysisError);
      // mpg123 complained about many frames: said once, with a count, in the cause.
      expect(String((refused as AudioAnalysisError).cause)).toMatch(/decoder: \d+ decoder messages: .*MPG123_ERR ×\d+/);
      const partly = await analyzeFile(path.join(dir, 'damaged-fifth.mp3'));
      expect(partly.warnings.join(' ')).toMatch(/partly damaged: about \d+% of it could not be decoded and was skipped \(\d+ decoder messages: .*MPG123_ERR/);
    } finally {
      for (const spy of spies) spy.mockRestore();
    }
    expect(printed.filter((line) => /mpg123|MPG123|sideband|decoder/i.test(line))).toEqual([]);
    // Outside a decode, the console is the console again.
    console.info('[reliability] console restored');
  });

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
