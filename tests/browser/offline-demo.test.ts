// The installable offline demo, from the production build served by plain Node (no Vite)
// under the app's CSP: the service worker precaches the app, onnxruntime's .wasm, the
// models and the demo song; after one visit, with the browser context offline, the app
// and the iframe embed page still dance; a new version replaces the old one cleanly.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { readFile, stat, writeFile } from 'node:fs/promises';
import path from 'node:path';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { launchChromium, watchPage } from '../helpers/browser.ts';
import { buildApp, serveWithCsp, type CspServer } from '../helpers/csp-server.ts';
import { viewportShotsWhilePlaying, waitForDance, waitForEngine } from './app-helpers.ts';
import { canvasDifference, largestJointMoveMetres, waitForWidgetPose } from './embed-page-probes.ts';
import { PRECACHE_PREFIX } from '../../web/offline/cache-plan.ts';

let app: Awaited<ReturnType<typeof buildApp>>;
let server: CspServer;
let browser: Browser;

interface Manifest {
  version: string;
  files: string[];
  sha256: Record<string, string>;
}

async function readManifest(): Promise<Manifest> {
  const code = await readFile(path.join(app.outDir, 'sw.js'), 'utf8');
  const match = /\{"version":"[0-9a-f]+","files":\[[^\]]*\],"sha256":\{[^}]*\}\}/.exec(code);
  if (!match) throw new Error('sw.js carries no precache manifest');
  const manifest = JSON.parse(match[0]) as Manifest;
  // Install stores only verified bytes: every precached file needs its build-time hash.
  for (const file of manifest.files) expect(manifest.sha256[file], file).toMatch(/^[0-9a-f]{64}$/);
  return manifest;
}

/** Opens the app once and waits until its service worker has precached everything and controls the page. */
async function firstVisit(context: BrowserContext, pathName: string): Promise<Page> {
  const page = await context.newPage();
  await page.goto(new URL(pathName, server.url).href);
  await page.evaluate(() => navigator.serviceWorker.ready.then(() => undefined));
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null, undefined, { timeout: 60_000 });
  return page;
}

const ourCaches = (page: Page): Promise<string[]> => page.evaluate(() => caches.keys());

/** Whether cache `name` holds `file`. */
const cacheHolds = (page: Page, name: string, file: string): Promise<boolean> =>
  page.evaluate(([n, f]) => caches.open(n).then((c) => c.match(f)).then((r) => r !== undefined), [name, file] as const);

beforeAll(async () => {
  app = await buildApp();
  server = await serveWithCsp(app.outDir);
  browser = await launchChromium({ extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
}, 180_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
  await app?.remove();
});

describe('offline demo', () => {
  it('the build precaches the pages, scripts, both onnxruntime .wasm builds, the models, the icons and the demo song; nothing else from public/', async () => {
    const { version, files } = await readManifest();
    expect(version).toMatch(/^[0-9a-f]{16}$/);
    for (const file of ['index.html', 'embed.html', 'docs.html', 'manifest.webmanifest', 'icons/icon-192.png', 'icons/icon-512.png',
      'models/spec.json', 'models/seeds.json', 'models/bps.onnx', 'models/rps.onnx', 'models/traj.onnx',
      'songs/songs.json', 'songs/groove-120.mp3', 'songs/groove-120.beats.json']) {
      expect(files, file).toContain(file);
    }
    // The plain WASM build (no WebGPU adapter) and the WebGPU (JSEP) one: offline works on either machine.
    const wasm = files.filter((f) => f.endsWith('.wasm'));
    expect(wasm).toHaveLength(2);
    expect(wasm.some((f) => /^assets\/ort-wasm-simd-threaded\.jsep-.+\.wasm$/.test(f))).toBe(true);
    expect(wasm.some((f) => /^assets\/ort-wasm-simd-threaded-.+\.wasm$/.test(f))).toBe(true);
    expect(files.some((f) => /^assets\/generation\.worker-.+\.js$/.test(f))).toBe(true);
    expect(files).not.toContain('models/fixture.json');
    expect(files).not.toContain('songs/waltz-90.mp3');
    expect(files).not.toContain('sw.js');
    for (const file of files) expect((await stat(path.join(app.outDir, file))).isFile(), file).toBe(true);
    const webManifest = JSON.parse(await readFile(path.join(app.outDir, 'manifest.webmanifest'), 'utf8')) as { icons: { src: string; sizes: string }[]; display: string; start_url: string };
    expect(webManifest.display).toBe('standalone');
    expect(webManifest.icons.map((i) => i.sizes)).toEqual(expect.arrayContaining(['192x192', '512x512']));
    for (const icon of webManifest.icons) expect(files).toContain(icon.src);
  });

  it('after one visit, with the network off, the app plays the demo dance and the embed page dances', async () => {
    const context = await browser.newContext();
    try {
      const first = await firstVisit(context, '/');
      const { version, files } = await readManifest();
      expect(await ourCaches(first)).toContain(`${PRECACHE_PREFIX}${version}`);
      const cachedCount = await first.evaluate((name) => caches.open(name).then((c) => c.keys()).then((k) => k.length), `${PRECACHE_PREFIX}${version}`);
      expect(cachedCount).toBe(files.length);

      await context.setOffline(true);
      // Not precached, so only the network could answer: it must fail now.
      expect(await first.evaluate(() => fetch('/songs/waltz-90.mp3?probe').then(() => 'online', () => 'offline'))).toBe('offline');
      await first.close();
      const page = await context.newPage();
      const problems = watchPage(page);
      await page.goto(new URL('/?song=demo&seed=11', server.url).href);
      await waitForEngine(page);
      await waitForDance(page);
      await page.click('#play-button');
      // The app dances: over 3 s of song the picture leaves the first shot's (pixels over
      // one second are not enough: a dancer may move little in one; tests/browser/app-dance
      // checks the pose per time exactly).
      const shots = await viewportShotsWhilePlaying(page, 0.5, 1, 4);
      const moved = shots.slice(1).map(({ shot }) => canvasDifference(shots[0].shot, shot));
      expect(Math.max(...moved), `picture change per later shot: ${moved.join(', ')}`).toBeGreaterThan(0.002);

      // The iframe embed page, never visited before, is precached as well: its widget dances
      // (the joints it draws move as the song plays).
      await page.goto(new URL('/embed.html?src=songs/groove-120.mp3&seed=4&autoplay&controls', server.url).href);
      await page.evaluate(() => (document.querySelector('dance-anyway') as HTMLElement).id = 'w');
      const drawn = await waitForWidgetPose(page, 'w', 0.5, 110_000);
      const later = await waitForWidgetPose(page, 'w', drawn.timeSeconds + 1);
      expect(largestJointMoveMetres(drawn, later)).toBeGreaterThan(0.05);
      expect(problems.list).toEqual([]);
    } finally {
      await context.close();
    }
  }, 240_000);

  it('a model damaged in transit fails the install: nothing is precached, and a clean visit installs', async () => {
    const context = await browser.newContext();
    try {
      // Before any page script: follow the worker that the page's own register() call
      // creates, from the moment the registration exists (no race with the install).
      await context.addInitScript(() => {
        const outcome = new Promise<string>((resolve) => {
          const register = ServiceWorkerContainer.prototype.register;
          ServiceWorkerContainer.prototype.register = function (this: ServiceWorkerContainer, ...args: Parameters<typeof register>) {
            const registering = register.apply(this, args);
            registering.then(
              (registration) => {
                const worker = registration.installing ?? registration.waiting ?? registration.active;
                if (!worker) return resolve('no worker');
                const settle = (): void => {
                  if (worker.state === 'redundant' || worker.state === 'activated') resolve(worker.state);
                };
                worker.addEventListener('statechange', settle);
                settle();
              },
              (error: unknown) => resolve(`register failed: ${String(error)}`),
            );
            return registering;
          };
        });
        (window as unknown as { swOutcome: Promise<string> }).swOutcome = outcome;
      });
      // The service worker's own fetches go through the context's routes too.
      await context.route('**/models/traj.onnx', async (route) => {
        const response = await route.fetch();
        const bytes = Buffer.from(await response.body());
        bytes[bytes.length >> 1] ^= 0xff;
        await route.fulfill({ response, body: bytes });
      });
      const page = await context.newPage();
      await page.goto(server.url);
      const outcome = await page.evaluate(() => (window as unknown as { swOutcome: Promise<string> }).swOutcome);
      expect(outcome).toBe('redundant');
      for (const name of (await ourCaches(page)).filter((n) => n.startsWith(PRECACHE_PREFIX))) {
        expect(await cacheHolds(page, name, '/models/traj.onnx')).toBe(false);
      }
      // The page's own model fetch may still be in the handler (the models are fetched side
      // by side now): it no longer matters, and fulfilling it after unrouting would throw.
      await context.unrouteAll({ behavior: 'ignoreErrors' });
      await page.close();
      const clean = await firstVisit(context, '/');
      const installed = (await ourCaches(clean)).filter((n) => n.startsWith(PRECACHE_PREFIX));
      expect(installed).toHaveLength(1);
      expect(await cacheHolds(clean, installed[0], '/models/traj.onnx')).toBe(true);
    } finally {
      await context.close();
    }
  }, 180_000);

  it('the app is installable; a new version installs beside the old, takes over on "Reload to update", and the old caches are deleted', async () => {
    const context = await browser.newContext();
    try {
      const page = await firstVisit(context, '/docs.html');
      // Installable: Chromium parses the manifest without errors and names no blocker
      // (but the test's own one: a Playwright context counts as incognito).
      const cdp = await context.newCDPSession(page);
      const appManifest = (await cdp.send('Page.getAppManifest')) as { url: string; errors: unknown[] };
      expect(appManifest.url).toBe(new URL('/manifest.webmanifest', server.url).href);
      expect(appManifest.errors).toEqual([]);
      const { installabilityErrors } = (await cdp.send('Page.getInstallabilityErrors')) as { installabilityErrors: { errorId: string }[] };
      expect(installabilityErrors.map((e) => e.errorId).filter((id) => id !== 'in-incognito')).toEqual([]);
      await cdp.detach();
      const old = await readManifest();
      // A new build: another version of sw.js (the browser compares its bytes).
      const swPath = path.join(app.outDir, 'sw.js');
      const newVersion = `${old.version.slice(0, 15)}${old.version.endsWith('0') ? '1' : '0'}`;
      await writeFile(swPath, (await readFile(swPath, 'utf8')).replace(`"version":"${old.version}"`, `"version":"${newVersion}"`));
      await page.evaluate(() => navigator.serviceWorker.getRegistration().then((r) => r?.update()));
      const offer = page.getByRole('button', { name: 'Reload to update' });
      await offer.waitFor({ timeout: 60_000 });
      // Until accepted, the old version keeps serving: both caches exist.
      expect(await ourCaches(page)).toEqual(expect.arrayContaining([`${PRECACHE_PREFIX}${old.version}`, `${PRECACHE_PREFIX}${newVersion}`]));
      await Promise.all([page.waitForEvent('load', { timeout: 60_000 }), offer.click()]);
      await page.waitForFunction(() => navigator.serviceWorker.controller !== null);
      const names = await ourCaches(page);
      expect(names.filter((n) => n.startsWith(PRECACHE_PREFIX))).toEqual([`${PRECACHE_PREFIX}${newVersion}`]);
    } finally {
      await context.close();
    }
  });
});
