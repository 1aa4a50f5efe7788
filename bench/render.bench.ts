// What one 3D frame of the dance costs the machine in headless Chromium (Debian's: WebGL on
// SwiftShader, i.e. software): the default dancer on a procedural dance, an 870 × 518 view
// (the app's stage on a 1280 × 800 window), posed, drawn and waited for until the GPU is
// done (one pixel read back), medians of RENDER_FRAMES frames per run. The stage's own
// choice where WebGL is software-rendered (web/render/software-gl.ts: no multisampling, a
// 1024² shadow map, half the window's pixel ratio: stage.ts SOFTWARE_RENDER_SCALE) against
// the full-quality one it draws with on a real GPU (4× MSAA, 2048², the window's pixel
// ratio: 1 here), alternating in the same browser; and the software choice at pixel ratio 1
// (what the stage drew before the scale), to show what the scale alone buys.
import type { ViteDevServer } from 'vite';
import { benchCase, median, type BenchCase } from './harness.ts';
import { openPage, startAppServer, type BrowserSession } from '../tests/helpers/browser.ts';

const FRAMES = Math.max(3, Number(process.env.RENDER_FRAMES ?? 8));
const RUNS = 5;

interface Page { server: ViteDevServer; session: BrowserSession }
let pagePromise: Promise<Page> | null = null;
let users = 0;

function harnessPage(): Promise<Page> {
  users++;
  pagePromise ??= (async () => {
    const { server, url } = await startAppServer();
    const session = await openPage(`${url}dev/character.html`);
    await session.page.waitForFunction(() => document.getElementById('status')?.textContent === 'ready', undefined, { timeout: 120_000 });
    return { server, session };
  })();
  return pagePromise;
}

async function release(): Promise<void> {
  if (--users > 0 || !pagePromise) return;
  const { server, session } = await pagePromise;
  pagePromise = null;
  await session.close();
  await server.close();
}

function frameCase(name: string, options: { antialias?: boolean; shadowMapSize?: number; pixelRatio?: number }, baseline?: string): BenchCase {
  return benchCase({
    name,
    unit: 'ms',
    iterations: RUNS,
    warmup: 1,
    reportsMs: true,
    ...(baseline ? { baseline } : {}),
    setup: harnessPage,
    run: async ({ session }) => {
      const { costs } = await session.page.evaluate(([o, n]) => window.characterHarness!.frameCosts(o, n), [options, FRAMES] as const);
      return median(costs);
    },
    teardown: release,
  });
}

const FULL = 'one frame, full quality (4× MSAA, 2048² shadow map)';

export const cases: BenchCase[] = [
  frameCase(FULL, { antialias: true, shadowMapSize: 2048, pixelRatio: 1 }),
  frameCase('one frame, no MSAA, 1024² shadow map, pixel ratio 1', { antialias: false, shadowMapSize: 1024, pixelRatio: 1 }, FULL),
  frameCase('one frame, the stage\'s own choice here (software WebGL: no MSAA, 1024² shadow map, pixel ratio 0.5)', {}, FULL),
];
