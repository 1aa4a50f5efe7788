// <dance-anyway> from the library build on a host page served under the app's strict
// CSP (tests/helpers/csp-server.ts): it dances with no violation and no request off the
// origin, and hostile attribute values come back as text in its message, never markup.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { mkdtemp, mkdir, rm, symlink, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { build } from 'vite';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { launchChromium, repoRoot, watchPage, type PageProblems } from '../helpers/browser.ts';
import { serveWithCsp, watchPolicy, type CspServer, type PolicyWatch } from '../helpers/csp-server.ts';
import { encodeMp3, longSong, renderSong } from '../../scripts/songs/index.ts';

const HOSTILE = '<img src=x onerror=alert(1)>';

// The host page's own script is a file: the policy forbids inline ones.
const EVENTS_JS = `
window.__events = [];
for (const el of document.querySelectorAll('dance-anyway')) {
  for (const type of ['ready', 'error']) el.addEventListener(type, (e) => window.__events.push({ id: el.id, type, detail: e.detail }));
}
`;

function hostPage(widget: string): string {
  return `<!doctype html><html lang="en"><head><meta charset="utf-8"><title>host</title><link rel="icon" href="data:,"></head><body>
<h1>A host page</h1>
${widget}
<script type="module" src="/site/events.js"></script>
<script type="module" src="/lib/dance-anyway.js"></script>
</body></html>`;
}

let root = '';
let server: CspServer;
let browser: Browser;

beforeAll(async () => {
  root = await mkdtemp(path.join(tmpdir(), 'csp-widget-'));
  await build({ configFile: path.join(repoRoot, 'vite.lib.config.ts'), build: { outDir: path.join(root, 'lib'), emptyOutDir: true }, logLevel: 'error' });
  await symlink(path.join(repoRoot, 'public/models'), path.join(root, 'models'));
  const site = path.join(root, 'site');
  await mkdir(site);
  const song = renderSong(longSong(8, { seed: 3 }));
  await writeFile(path.join(site, 'song.mp3'), await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 128 }));
  await writeFile(path.join(site, 'events.js'), EVENTS_JS);
  await writeFile(path.join(site, 'index.html'), hostPage('<dance-anyway id="w" src="/site/song.mp3" seed="5" controls></dance-anyway>'));
  // Every string attribute the widget reads, set to markup.
  const attributes = ['src', 'seed', 'character', 'models'].map((name) => `${name}="${HOSTILE.replace(/"/g, '&quot;')}"`).join(' ');
  await writeFile(path.join(site, 'hostile.html'), hostPage(`<dance-anyway id="h" ${attributes} controls></dance-anyway>`));
  server = await serveWithCsp(root);
  browser = await launchChromium({ extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
}, 120_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
  if (root) await rm(root, { recursive: true, force: true });
});

async function open(page: string): Promise<{ context: BrowserContext; page: Page; policy: PolicyWatch; problems: PageProblems }> {
  const context = await browser.newContext();
  const policy = await watchPolicy(context);

  const tab = await context.newPage();
  const problems = watchPage(tab);
  tab.on('dialog', (dialog) => {
    problems.list.push(`dialog opened: ${dialog.message()}`);
    void dialog.dismiss();
  });
  await tab.goto(new URL(page, server.url).href);
  return { context, page: tab, policy, problems };
}

type WidgetEvent = { id: string; type: string; detail: unknown };
const events = (page: Page): Promise<WidgetEvent[]> => page.evaluate(() => (window as unknown as { __events: WidgetEvent[] }).__events);

describe('<dance-anyway> under the strict CSP', () => {
  it('gets ready and dances with no violation and only same-origin requests', async () => {
    const { context, page, policy, problems } = await open('/site/index.html');
    try {
      await page.waitForFunction(() => (window as unknown as { __events?: { type: string }[] }).__events?.some((e) => e.type === 'ready' || e.type === 'error'), undefined, { timeout: 110_000, polling: 250 });
      expect((await events(page)).filter((e) => e.type === 'error')).toEqual([]);
      expect(policy.violations).toEqual([]);
      expect(problems.list).toEqual([]);
      expect(server.notFound).toEqual([]);
      expect(policy.thirdParty(server.url.replace(/\/$/, ''))).toEqual([]);
      expect(policy.requests.some((url) => url.endsWith('/models/bps.onnx'))).toBe(true);
    } finally {
      await context.close();
    }
  });

  it('hostile attribute values are reported as text; no element is made from them', async () => {
    const { context, page, policy, problems } = await open('/site/hostile.html');
    try {
      await page.waitForFunction(() => (window as unknown as { __events?: { type: string }[] }).__events?.some((e) => e.type === 'error' || e.type === 'ready'), undefined, { timeout: 30_000, polling: 100 });
      const found = await page.evaluate(() => {
        const host = document.getElementById('h')!;
        const shadow = host.shadowRoot!;
        const all = [document, shadow].flatMap((r) => [...r.querySelectorAll('*')]);
        return {
          images: all.filter((el) => el.tagName === 'IMG').length,
          handlers: all.flatMap((el) => [...el.attributes].map((a) => a.name)).filter((n) => n.startsWith('on')),
          text: shadow.textContent ?? '',
        };
      });
      expect((await events(page)).map((e) => e.type)).toEqual(['error']);
      expect(found.images).toBe(0);
      expect(found.handlers).toEqual([]);
      expect(found.text).toContain('<img'); // shown as the text it is
      expect(problems.list.filter((p) => p.startsWith('dialog'))).toEqual([]);
      expect(policy.violations).toEqual([]);
    } finally {
      await context.close();
    }
  });
});
