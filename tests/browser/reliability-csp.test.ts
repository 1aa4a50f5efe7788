// The production build under the strict Content-Security-Policy of SECURITY.md, served by
// a plain Node server (no Vite): the demo song and a song of the user's own are danced,
// and live mode listens to a (fake) microphone, with no CSP violation, no request to
// another origin, and a file name full of markup shown as text (no element made from it).
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import path from 'node:path';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { launchChromium, repoRoot, watchPage, type PageProblems } from '../helpers/browser.ts';
import { APP_CSP, buildApp, serveWithCsp, watchPolicy, type CspServer, type PolicyWatch } from '../helpers/csp-server.ts';
import { waitForDance, waitForEngine } from './app-helpers.ts';
import { keepOpenedStreams, waitForTracksEnded } from './microphone-probes.ts';
import { encodeWav, projectSong, renderSong } from '../../scripts/songs/index.ts';
import { mkdtemp, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';

const DEMO_SONG = path.join(repoRoot, 'public/songs/groove-120.mp3');
/** A name that would run script if any code put it into innerHTML. */
const HOSTILE_NAME = '<img src=x onerror=alert(1)>.mp3';

let app: Awaited<ReturnType<typeof buildApp>>;
let server: CspServer;
let browser: Browser;
let context: BrowserContext;
let page: Page;
let policy: PolicyWatch;
let problems: PageProblems;
let micDir = '';

beforeAll(async () => {
  app = await buildApp();
  server = await serveWithCsp(app.outDir);
  // What the fake microphone hears: a project song (live mode's check below).
  micDir = await mkdtemp(path.join(tmpdir(), 'csp-mic-'));
  const heard = renderSong({ ...projectSong('groove-120'), durationSeconds: 20, sampleRateHz: 44100, channelCount: 1 });
  const wav = path.join(micDir, 'room.wav');
  await writeFile(wav, encodeWav(heard.channels, 44100));
  browser = await launchChromium({
    extraArgs: ['--autoplay-policy=no-user-gesture-required', '--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream', `--use-file-for-fake-audio-capture=${wav}`],
  });
  context = await browser.newContext();
  policy = await watchPolicy(context);
  page = await context.newPage();
  problems = watchPage(page);
  page.on('dialog', (dialog) => {
    problems.list.push(`dialog opened: ${dialog.message()}`);
    void dialog.dismiss();
  });
  await page.goto(server.url);
  await waitForEngine(page);
}, 180_000);

afterAll(async () => {
  await context?.close();
  await browser?.close();
  await server?.close();
  await app?.remove();
  if (micDir) await rm(micDir, { recursive: true, force: true });
});

describe('the app under a strict CSP', () => {
  it('every response carries the policy and the built page has no inline script', async () => {
    const response = await page.request.get(server.url);
    expect(response.headers()['content-security-policy']).toBe(APP_CSP);
    const html = await response.text();
    const inline = [...html.matchAll(/<script\b([^>]*)>([\s\S]*?)<\/script>/g)].filter(([, attrs, body]) => !/\bsrc=/.test(attrs) || body.trim() !== '');
    expect(inline.map((m) => m[0].slice(0, 120))).toEqual([]);
    expect(html).not.toMatch(/\son[a-z]+=/i); // no inline event handlers
  });

  it('a user song with a hostile file name dances; the name is text, no element is made from it', async () => {
    const bytes = await import('node:fs/promises').then((fs) => fs.readFile(DEMO_SONG));
    await page.setInputFiles('#song-input', { name: HOSTILE_NAME, mimeType: 'audio/mpeg', buffer: bytes });
    await waitForDance(page);
    expect(await page.$$('img[src="x"]')).toEqual([]);
    const inDom = await page.evaluate((name) => {
      const texts: string[] = [];
      const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
      while (walker.nextNode()) if (walker.currentNode.textContent?.includes('onerror')) texts.push(walker.currentNode.textContent);
      const attributes = [...document.querySelectorAll('*')].flatMap((el) => [...el.attributes].filter((a) => a.name.startsWith('on')).map((a) => a.name));
      return { texts, attributes, shown: document.body.textContent?.includes(name.replace(/\.mp3$/, '')) ?? false };
    }, HOSTILE_NAME);
    expect(inDom.attributes).toEqual([]);
    expect(inDom.shown).toBe(true); // the name is shown, as text
    expect(problems.list.filter((p) => p.startsWith('dialog'))).toEqual([]);
  });

  it('a new dance on the same song works, then the demo song', async () => {
    await page.click('#new-dance');
    await waitForDance(page);
    await page.setInputFiles('#song-input', DEMO_SONG);
    await waitForDance(page);
    expect(await page.textContent('#song-title')).toContain('groove-120');
  });

  it('live mode: Listen dances to the microphone (worklet and workers allowed by the policy), Stop ends the track', async () => {
    await keepOpenedStreams(page);
    await page.click('#listen-again'); // a song is loaded: the song card's Listen
    await page.waitForFunction(() => document.querySelector<HTMLElement>('#live-readout')?.dataset.mode === 'dancing', undefined, { timeout: 60_000, polling: 200 });
    await page.waitForFunction(() => document.querySelector<HTMLElement>('#live-readout')?.dataset.dancingSince !== undefined, undefined, { timeout: 30_000, polling: 200 });
    await page.click('#stop-listening');
    await waitForTracksEnded(page);
    expect(await page.isHidden('#live-panel')).toBe(true);
  });

  it('no CSP violation, no console error, and every request went to the app origin', () => {
    expect(policy.violations).toEqual([]);
    expect(problems.list).toEqual([]);
    expect(policy.requests.length).toBeGreaterThan(5);
    expect(policy.thirdParty(server.url.replace(/\/$/, ''))).toEqual([]);
  });

  it('the watch itself works: an inline script and a third-party fetch are caught (and blocked)', async () => {
    const probe = await browser.newContext();
    try {
      const watch = await watchPolicy(probe);
      const tab = await probe.newPage();
      await tab.goto(server.url);
      const outcome = await tab.evaluate(async () => {
        const script = document.createElement('script');
        script.textContent = 'window.__inlineRan = true;';
        document.body.append(script);
        const fetched = await fetch('https://third-party.example/collect').then(() => 'sent', () => 'blocked');
        return { inlineRan: (window as unknown as { __inlineRan?: boolean }).__inlineRan === true, fetched };
      });
      expect(outcome).toEqual({ inlineRan: false, fetched: 'blocked' });
      await expect.poll(() => watch.violations.length).toBeGreaterThanOrEqual(2);
      expect(watch.violations.join('\n')).toMatch(/script-src/);
      expect(watch.violations.join('\n')).toMatch(/connect-src/);
    } finally {
      await probe.close();
    }
  });
});
