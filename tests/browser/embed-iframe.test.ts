// The iframe embed as a site would use it: the snippet copied from the docs page (app
// build, plain Node server) is pasted into a page of another origin; the frame dances
// and its events reach the host page as messages.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { mkdtemp, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { Browser } from 'playwright-core';
import { launchChromium, watchPage } from '../helpers/browser.ts';
import { APP_CSP, buildApp, serveWithCsp, type CspServer } from '../helpers/csp-server.ts';

let app: Awaited<ReturnType<typeof buildApp>>;
let appServer: CspServer;
let hostServer: CspServer;
let hostDir = '';
let browser: Browser;

// The embed page must be framable by any site, so its policy opens frame-ancestors.
const EMBEDDABLE_CSP = APP_CSP.replace("frame-ancestors 'self'", 'frame-ancestors *');
const HOST_JS = `
window.__messages = [];
window.addEventListener('message', (event) => {
  if (event.data && event.data.source === 'dance-anyway') window.__messages.push({ origin: event.origin, type: event.data.type, detail: event.data.detail });
});
`;

beforeAll(async () => {
  app = await buildApp();
  appServer = await serveWithCsp(app.outDir, EMBEDDABLE_CSP);
  hostDir = await mkdtemp(path.join(tmpdir(), 'embed-host-'));
  await writeFile(path.join(hostDir, 'host.js'), HOST_JS);
  hostServer = await serveWithCsp(hostDir, "default-src 'self'; img-src 'self' data:; frame-src *; script-src 'self'");
  browser = await launchChromium({ extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
}, 180_000);

afterAll(async () => {
  await browser?.close();
  await appServer?.close();
  await hostServer?.close();
  await app?.remove();
  if (hostDir) await rm(hostDir, { recursive: true, force: true });
});

describe('iframe embed', () => {
  it('the docs page snippet, pasted on another origin, shows a dancer that plays and reports ready', async () => {
    const context = await browser.newContext();
    try {
      const docs = await context.newPage();
      const docsProblems = watchPage(docs);
      await docs.goto(new URL('docs.html', appServer.url).href);
      // The demo song is filled in once songs.json is read; then choose options.
      await docs.waitForFunction(() => (document.getElementById('opt-src') as HTMLInputElement).value.endsWith('.mp3'));
      await docs.fill('#opt-seed', '9');
      await docs.check('#opt-autoplay');
      const snippet = (await docs.textContent('#iframe-snippet')) ?? '';
      expect(snippet).toMatch(/^<iframe src="[^"]+embed\.html\?src=[^"]*seed=9[^"]*autoplay=1[^"]*"/);
      // Text, not markup: the code element holds no elements.
      expect(await docs.evaluate(() => document.getElementById('iframe-snippet')!.childElementCount)).toBe(0);
      const scriptSnippet = (await docs.textContent('#script-snippet')) ?? '';
      expect(scriptSnippet).toContain(`<script type="module" src="${new URL('lib/dance-anyway.js', appServer.url).href}"></script>`);
      expect(docsProblems.list).toEqual([]);

      await writeFile(
        path.join(hostDir, 'index.html'),
        `<!doctype html><html lang="en"><head><meta charset="utf-8"><title>host</title><link rel="icon" href="data:,"></head><body><h1>My blog</h1>\n${snippet}\n<script src="/host.js"></script></body></html>`,
      );
      const host = await context.newPage();
      const hostProblems = watchPage(host);
      await host.goto(hostServer.url);
      await host.waitForFunction(() => (window as unknown as { __messages: { type: string }[] }).__messages.some((m) => m.type === 'ready' || m.type === 'error'), undefined, { timeout: 110_000, polling: 250 });
      const messages = await host.evaluate(() => (window as unknown as { __messages: { origin: string; type: string; detail: unknown }[] }).__messages);
      expect(messages.filter((m) => m.type === 'error')).toEqual([]);
      expect(messages.find((m) => m.type === 'ready')).toMatchObject({ origin: new URL(appServer.url).origin, detail: { seed: 9 } });
      const frame = host.frames().find((f) => f.url().includes('/embed.html'));
      expect(frame).toBeDefined();
      await frame!.waitForFunction(() => (document.querySelector('dance-anyway') as HTMLElement & { currentTime: number }).currentTime > 1, undefined, { timeout: 30_000, polling: 50 });
      expect(hostProblems.list).toEqual([]);
    } finally {
      await context.close();
    }
  }, 240_000);
});
