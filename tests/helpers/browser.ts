// The one place that starts Chromium and the app server for browser tests.
import { chromium, type Browser, type BrowserContext, type Page } from 'playwright-core';
import { createServer, type ViteDevServer } from 'vite';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

export const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');

const CHROMIUM_PATHS = ['/usr/bin/chromium', '/usr/bin/chromium-browser'];

/** Flags from the developers' brief: no sandbox (root in a container), nothing phoning home. */
export const CHROMIUM_FLAGS: readonly string[] = Object.freeze([
  '--no-sandbox',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
]);

export interface LaunchOptions {
  /** Ask for a WebGPU adapter (SwiftShader here: correct but slow). */
  webgpu?: boolean;
  extraArgs?: string[];
}

export function chromiumPath(): string {
  const found = CHROMIUM_PATHS.find((p) => existsSync(p));
  if (!found) {
    throw new Error(
      `Chromium not found at ${CHROMIUM_PATHS.join(' or ')}. Run "bash scripts/setup.sh chromium" (or "npm test", which sets it up).`,
    );
  }
  return found;
}

export async function launchChromium(options: LaunchOptions = {}): Promise<Browser> {
  const args = [...CHROMIUM_FLAGS, ...(options.extraArgs ?? [])];
  if (options.webgpu) args.push('--enable-unsafe-webgpu', '--enable-features=Vulkan');
  return chromium.launch({ executablePath: chromiumPath(), headless: true, args });
}

/** Starts the app's Vite dev server on a free loopback port. */
export async function startAppServer(): Promise<{ server: ViteDevServer; url: string }> {
  const server = await createServer({
    configFile: path.join(repoRoot, 'vite.config.ts'),
    // No HMR: a file saved by anyone while a test runs must not reload the page under test.
    server: { port: 0, host: '127.0.0.1', hmr: false },
    logLevel: 'error',
    clearScreen: false,
  });
  await server.listen();
  const address = server.httpServer?.address();
  if (!address || typeof address === 'string') throw new Error('Vite server has no TCP address');
  return { server, url: `http://127.0.0.1:${address.port}/` };
}

/** Problems a page reported: console errors, uncaught exceptions, failed or 4xx/5xx requests. */
export interface PageProblems {
  readonly list: string[];
}

/** Records every console error, page error and failed request of a page. */
export function watchPage(page: Page): PageProblems {
  const list: string[] = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') list.push(`console.error: ${msg.text()}`);
  });
  page.on('pageerror', (err) => list.push(`pageerror: ${err.message}`));
  page.on('requestfailed', (req) => list.push(`request failed: ${req.url()} (${req.failure()?.errorText ?? '?'})`));
  page.on('response', (res) => {
    if (res.status() >= 400) list.push(`HTTP ${res.status()}: ${res.url()}`);
  });
  return { list };
}

/** A browser, a context and a watched page on the running app. Close with `session.close()`. */
export interface BrowserSession {
  browser: Browser;
  context: BrowserContext;
  page: Page;
  problems: PageProblems;
  close(): Promise<void>;
}

export async function openPage(url: string, options: LaunchOptions = {}): Promise<BrowserSession> {
  const browser = await launchChromium(options);
  const context = await browser.newContext();
  const page = await context.newPage();
  const problems = watchPage(page);
  await page.goto(url);
  return {
    browser,
    context,
    page,
    problems,
    close: async () => {
      await context.close();
      await browser.close();
    },
  };
}
