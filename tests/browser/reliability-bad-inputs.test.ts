// The bad-input corpus (tests/helpers/bad-inputs.ts) dropped on the app page one after
// another, in one page: each gets its plain message in the alert (or a dance), within a
// time bound; 60-minute files are refused before they are decoded; malformed rigs are
// refused and the default dancer stays; a corrupted or mismatched model set stops the
// engine with a message that names the file. After all of it the demo song dances.
// The production build is served (under the strict CSP): Vite's dev server reloads the
// page whenever someone edits web/, which would cut a long sequence like this one short.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { launchChromium, repoRoot, watchPage, type PageProblems } from '../helpers/browser.ts';
import { buildApp, serveWithCsp, watchPolicy, type CspServer, type PolicyWatch } from '../helpers/csp-server.ts';
import { TOO_LONG, badAudioInputs, badCharacterInputs, hourLongMp3, writeHourLongWav, type BadAudioInput } from '../helpers/bad-inputs.ts';
import { waitForDance, waitForEngine } from './app-helpers.ts';

const DEMO_SONG = path.join(repoRoot, 'public/songs/groove-120.mp3');

let app: Awaited<ReturnType<typeof buildApp>>;
let server: CspServer;
let url: string;
let browser: Browser;
let session: { page: Page; problems: PageProblems; policy: PolicyWatch };
let corpus: BadAudioInput[] = [];
let dir = '';

beforeAll(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'reliability-browser-'));
  corpus = await badAudioInputs(10);
  app = await buildApp();
  server = await serveWithCsp(app.outDir);
  url = server.url;
  browser = await launchChromium({ extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
  const context = await browser.newContext();
  const policy = await watchPolicy(context);
  const page = await context.newPage();
  session = { page, problems: watchPage(page), policy };
  await page.goto(url);
  await waitForEngine(page);
}, 180_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
  await app?.remove();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

type Outcome = { kind: 'alert'; message: string } | { kind: 'danced' };

/** Waits for the page's answer to the song just chosen: an alert or a finished dance. */
async function outcomeOf(page: Page, timeoutMs: number): Promise<Outcome> {
  await page.waitForFunction(() => {
    const alert = document.getElementById('alert');
    if (alert && !alert.hidden) return true;
    const bvh = document.querySelector<HTMLButtonElement>('button[data-export="bvh"]');
    return bvh !== null && !bvh.disabled;
  }, undefined, { timeout: timeoutMs, polling: 100 });
  const message = await page.$eval('#alert', (el) => ((el as HTMLElement).hidden ? null : (el.querySelector('p')?.textContent ?? '')));
  return message === null ? { kind: 'danced' } : { kind: 'alert', message };
}

async function dismissAlert(page: Page): Promise<void> {
  if (await page.isVisible('#alert')) await page.click('#alert button');
}

describe('bad songs through the app', () => {
  it('each corpus entry gets its message or a dance, within 60 s; the demo song dances afterwards', async () => {
    const { page } = session;
    const seen: string[] = [];
    for (const input of corpus) {
      await dismissAlert(page);
      await page.setInputFiles('#song-input', { name: input.name, mimeType: 'application/octet-stream', buffer: Buffer.from(input.bytes) }).catch((error: unknown) => {
        throw new Error(`${input.name}: the page did not take the file; before: ${seen.join(' | ')}`, { cause: error });
      });
      const outcome = await outcomeOf(page, 60_000).catch(async (error: unknown) => {
        const state = await page.evaluate(() => ({ progress: document.getElementById('progress-card')?.textContent, status: document.getElementById('export-status')?.textContent }));
        throw new Error(`${input.name}: no answer within 60 s (${JSON.stringify(state)}); before: ${seen.join(' | ')}`, { cause: error });
      });
      seen.push(`${input.name}: ${outcome.kind === 'alert' ? outcome.message : 'danced'}`);
      const expected = input.outcome;
      // A damaged file may be refused or danced to; the others exactly as listed.
      const refusal = expected.kind === 'refused' || (expected.kind === 'refused-or-analysed' && outcome.kind === 'alert') ? expected : null;
      if (refusal) {
        expect(outcome, `${input.name} (${input.about})`).toMatchObject({ kind: 'alert' });
        expect((outcome as { message: string }).message, input.name).toMatch(refusal.message);
        // Back at the start: another song can be chosen.
        expect(await page.isVisible('#pick-song'), input.name).toBe(true);
      } else {
        expect(outcome, `${input.name} (${input.about}); so far: ${seen.join(' | ')}`).toEqual({ kind: 'danced' });
        if (expected.kind === 'refused-or-analysed') {
          const tempo = Number((await page.textContent('#fact-tempo'))?.replace(/ BPM$/, ''));
          expect(Math.abs(tempo - expected.tempoBpm), `${input.name}: tempo ${tempo}`).toBeLessThan(3);
        }
      }
    }
    await dismissAlert(page);
    await page.setInputFiles('#song-input', DEMO_SONG);
    await waitForDance(page);
    console.log(`[reliability] bad songs in the browser:\n  ${seen.join('\n  ')}`);
  }, 600_000);

  it('60-minute WAV and MP3 files are refused from their headers within 15 s', async () => {
    const { page } = session;
    const wav = path.join(dir, 'an-hour.wav');
    writeHourLongWav(wav, 60);
    const mp3 = path.join(dir, 'an-hour.mp3');
    writeFileSync(mp3, await hourLongMp3(60));
    for (const file of [wav, mp3]) {
      await dismissAlert(page);
      const started = performance.now();
      await page.setInputFiles('#song-input', file);
      const outcome = await outcomeOf(page, 15_000);
      expect(outcome, file).toMatchObject({ kind: 'alert', message: expect.stringMatching(TOO_LONG) });
      expect(performance.now() - started).toBeLessThan(15_000);
    }
    await dismissAlert(page);
  }, 60_000);

  it('malformed rigs are refused with a message; the default dancer stays and the demo still dances', async () => {
    const { page } = session;
    for (const input of badCharacterInputs()) {
      await dismissAlert(page);
      const before = await page.textContent('#export-status');
      await page.setInputFiles('#rig-input', { name: input.name, mimeType: 'application/octet-stream', buffer: Buffer.from(input.bytes) });
      await page.waitForFunction(
        (previous) => {
          const alert = document.getElementById('alert')!;
          const status = document.getElementById('export-status')!.textContent ?? '';
          return !alert.hidden || (status !== previous && !status.startsWith('Loading the rig'));
        },
        before,
        { timeout: 30_000, polling: 100 },
      );
      const shown = (await page.$eval('#alert', (el) => ((el as HTMLElement).hidden ? '' : el.textContent ?? ''))) || ((await page.textContent('#export-status')) ?? '');
      expect(shown, `${input.name} (${input.about})`).toMatch(input.message);
      expect(await page.isDisabled('input[name="character"][value="rig"]'), input.name).toBe(true);
    }
    await dismissAlert(page);
    await page.setInputFiles('#song-input', DEMO_SONG);
    await waitForDance(page);
    expect(session.problems.list.filter((p) => /pageerror/.test(p))).toEqual([]);
    expect(session.policy.violations).toEqual([]);
    expect(session.policy.thirdParty(url.replace(/\/$/, ''))).toEqual([]);
  }, 240_000);
});

describe('a damaged model set', () => {
  it.each([
    ['bps.onnx with one byte flipped', 'bps.onnx', (bytes: Buffer) => { const b = Buffer.from(bytes); b[b.length >> 1] ^= 0xff; return b; }, /bps\.onnx/, true],
    ['spec.json with the wrong window', 'spec.json', (bytes: Buffer) => Buffer.from(bytes.toString('utf8').replace('"windowFrames":70', '"windowFrames":80')), /spec\.json/, false],
  ])('%s: the engine stops with a message naming the file', async (_label, file, damage, message, reloadAfter) => {
    const original = await readFile(path.join(repoRoot, 'public/models', file));
    const damaged = damage(original);
    expect(damaged.equals(original)).toBe(false);
    // A fresh context: its Cache Storage is empty, so the damaged file is what loads.
    // Service workers off: the offline worker precaches the models at install, so a file
    // damaged then stays until the next app version (a known limit, not what this tests);
    // here the engine's own checks and recovery are under test.
    const context = await browser.newContext({ serviceWorkers: 'block' });
    const probe = await context.newPage();
    try {
      await probe.route(`**/models/${file}`, (route) => route.fulfill({ status: 200, body: damaged, contentType: 'application/octet-stream' }));
      await probe.goto(url);
      await probe.waitForFunction(() => document.body.dataset.engine === 'ready' || document.body.dataset.engine === 'error', undefined, { timeout: 90_000 });
      expect(await probe.evaluate(() => document.body.dataset.engine)).toBe('error');
      const shown = `${await probe.textContent('#alert')} ${await probe.textContent('#backend-detail')}`;
      expect(shown).toMatch(message);
      expect(shown).not.toMatch(/\[object|undefined/);
      console.log(`[reliability] ${_label}: ${shown}`);
      if (reloadAfter) {
        // Once the real files are served again, a reload is all it takes.
        await probe.unroute(`**/models/${file}`);
        await probe.reload();
        await waitForEngine(probe);
      }
    } finally {
      await context.close();
    }
  }, 200_000);
});
