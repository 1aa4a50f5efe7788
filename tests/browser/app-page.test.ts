// The app page without a song: layout at desktop and phone widths, accessible names,
// the help dialog, and bad input reported in plain words (never as markup).
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { openPage, startAppServer, type BrowserSession } from '../helpers/browser.ts';
import { dropFileFromWindow, interactiveNames, waitForEngine } from './app-helpers.ts';

let server: ViteDevServer;
let url: string;
let session: BrowserSession;

beforeAll(async () => {
  ({ server, url } = await startAppServer());
  session = await openPage(url);
  await waitForEngine(session.page);
});
afterAll(async () => {
  await session?.close();
  await server?.close();
});

describe('the app page before a song', () => {
  test('shows the start screen, the backend and no errors', async () => {
    const { page } = session;
    expect(await page.textContent('h1')).toBe('DanceAnyWay');
    expect(await page.isVisible('#pick-song')).toBe(true);
    expect(await page.isVisible('#demo-song')).toBe(true);
    expect(await page.textContent('#backend-badge')).toMatch(/^(WebGPU|WASM)$/);
    expect(await page.getAttribute('#backend-badge', 'aria-label')).toMatch(/Network runtime: (WebGPU|WASM)/);
    expect(session.problems.list).toEqual([]);
  });

  test('every control has an accessible name', async () => {
    const controls = await interactiveNames(session.page);
    expect(controls.length).toBeGreaterThan(15);
    expect(controls.filter((c) => c.name === '')).toEqual([]);
    const names = controls.map((c) => c.name);
    for (const expected of ['Play', 'Song position', 'New dance', 'Help and keyboard shortcuts', 'Orbit', 'Follow', 'Stick figure']) {
      expect(names.some((n) => n.startsWith(expected))).toBe(true);
    }
  });

  test('at 375 px wide nothing scrolls sideways and the main controls are on screen', async () => {
    const { page } = session;
    await page.setViewportSize({ width: 375, height: 740 });
    try {
      const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
      expect(overflow).toBeLessThanOrEqual(0);
      for (const selector of ['#pick-song', '#demo-song', '#play-button', '.timeline', '#help-button']) {
        const box = await page.locator(selector).boundingBox();
        expect(box, selector).not.toBeNull();
        expect(box!.x).toBeGreaterThanOrEqual(0);
        expect(box!.x + box!.width).toBeLessThanOrEqual(375);
        expect(box!.width).toBeGreaterThan(20);
      }
    } finally {
      await page.setViewportSize({ width: 1280, height: 720 });
    }
  });

  test('"?" opens the keyboard help, Escape closes it', async () => {
    const { page } = session;
    await page.locator('body').press('Shift+Slash');
    await page.waitForSelector('#help-dialog[open]');
    const text = await page.textContent('#help-dialog');
    expect(text).toContain('Play or pause');
    expect(text).toContain('Seek back or forward 5 seconds');
    await page.keyboard.press('Escape');
    await page.waitForSelector('#help-dialog:not([open])', { state: 'attached' });
    expect(await page.evaluate(() => (document.getElementById('help-dialog') as HTMLDialogElement).open)).toBe(false);
  });

  test('a file that is not audio gets a plain message, and its name is never markup', async () => {
    const { page } = session;
    const hostile = '<img src=x onerror="window.__pwned=1">.mp3';
    await page.evaluate((name) => {
      (window as unknown as Record<string, File>).__badFile = new File([new Uint8Array(3000).fill(7)], name, { type: 'audio/mpeg' });
    }, hostile);
    await dropFileFromWindow(page, '__badFile');
    await page.waitForSelector('#alert:not([hidden])', { timeout: 30_000 });
    const message = (await page.textContent('#alert p')) ?? '';
    expect(message.length).toBeGreaterThan(10);
    expect(message).not.toMatch(/undefined|\[object|Error:/);
    expect(await page.$$('img[src="x"]')).toEqual([]);
    expect(await page.evaluate(() => (window as unknown as { __pwned?: number }).__pwned)).toBeUndefined();
    // Back at the start screen, ready for another song.
    expect(await page.isVisible('#pick-song')).toBe(true);
    expect(await page.isDisabled('#play-button')).toBe(true);
    await page.click('#alert button');
    expect(await page.isHidden('#alert')).toBe(true);
  });
});
