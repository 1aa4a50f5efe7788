// The embed docs page (docs.html, on the app's dev server): its three ways to embed, in
// order, as labelled regions; the npm section's commands exactly as the package build
// makes them (the one version, root package.json's); every Copy button named for what it
// copies and working from the keyboard.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import type { ViteDevServer } from 'vite';
import { openPage, repoRoot, startAppServer, type BrowserSession } from '../helpers/browser.ts';

let server: ViteDevServer;
let session: BrowserSession;
let version = '';

beforeAll(async () => {
  version = (JSON.parse(await readFile(path.join(repoRoot, 'package.json'), 'utf8')) as { version: string }).version;
  const app = await startAppServer();
  server = app.server;
  session = await openPage(new URL('docs.html', app.url).href);
  await session.context.grantPermissions(['clipboard-read', 'clipboard-write'], { origin: app.url.replace(/\/$/, '') });
  // The snippets are filled in once the demo song's URL is known.
  await session.page.waitForFunction(() => (document.getElementById('opt-src') as HTMLInputElement | null)?.value.endsWith('.mp3'), undefined, { timeout: 60_000 });
}, 120_000);

afterAll(async () => {
  await session?.close();
  await server?.close();
});

describe('the embed docs page', () => {
  it('offers one script tag, npm and an iframe, in that order, each a region named by its heading', async () => {
    const { page } = session;
    const names = await page.locator('main section[aria-labelledby]').evaluateAll((sections) =>
      sections.map((s) => document.getElementById(s.getAttribute('aria-labelledby') ?? '')?.textContent ?? ''),
    );
    expect(names.slice(0, 3)).toEqual(['One script tag', 'npm', 'An iframe']);
    for (const name of ['One script tag', 'npm', 'An iframe']) await expect(page.getByRole('region', { name, exact: true }).count()).resolves.toBe(1);
  });

  it("the npm section gives the exact commands: pack in the repository, install this version's tarball, import, the element", async () => {
    const { page } = session;
    const npm = page.getByRole('region', { name: 'npm', exact: true });
    const code = async (id: string): Promise<string> => (await npm.locator(`code#${id}`).textContent()) ?? '';
    expect(await code('npm-pack')).toBe('npm install && npm run build:package && npm pack ./dist/package');
    expect(await code('npm-install-tarball')).toBe(`npm install <path-to-the-repository>/dance-anyway-${version}.tgz`);
    expect(await code('npm-install')).toBe('npm install dance-anyway');
    expect(await code('npm-import')).toBe("import 'dance-anyway';");
    // The element is the script snippet's second line, and follows the options form.
    await page.fill('#opt-seed', '12');
    const element = await code('npm-element');
    expect(element).toMatch(/^<dance-anyway src="[^"]+\.mp3" seed="12" controls style="[^"]+"><\/dance-anyway>$/);
    expect(((await page.locator('#script-snippet').textContent()) ?? '').split('\n')[1]).toBe(element);
    // Text, never markup: the code elements hold no elements.
    expect(await npm.locator('code').evaluateAll((codes) => codes.reduce((n, c) => n + c.childElementCount, 0))).toBe(0);
  });

  it('every Copy button has a name of its own, is reached with Tab and copies its snippet with Enter', async () => {
    const { page, problems } = session;
    const buttons = page.getByRole('button', { name: /^Copy\b/ });
    const labels = await buttons.evaluateAll((all) => all.map((b) => b.getAttribute('aria-label') ?? b.textContent ?? ''));
    expect(labels.length).toBe(7);
    expect(new Set(labels).size).toBe(labels.length);
    const copyPack = page.getByRole('button', { name: 'Copy the commands that make the package' });
    // Tab from the control before it (the script snippet's Copy button) reaches it next.
    await page.getByRole('button', { name: 'Copy the script tag snippet' }).focus();
    await page.keyboard.press('Tab');
    expect(await copyPack.evaluate((b) => b === document.activeElement)).toBe(true);
    await page.keyboard.press('Enter');
    await expect.poll(() => page.locator('#copy-status').textContent()).toBe('Copied to the clipboard.');
    expect(await page.evaluate(() => navigator.clipboard.readText())).toBe('npm install && npm run build:package && npm pack ./dist/package');
    expect(problems.list).toEqual([]);
  });
});
