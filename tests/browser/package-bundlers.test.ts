// The npm package as a site developer gets it: `npm pack` (scripts/build-package.ts's
// output), the tarball installed into a scratch site, the site built by Vite and by
// webpack with no config for the widget, each build served under the app's strict CSP
// (tests/helpers/csp-server.ts). Real Chromium sees the widget get ready and dance, with
// no console error, no CSP violation and no request off the site's origin: the workers,
// onnxruntime's .wasm and the models all came out of the site's own build.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { mkdtemp, readFile, readdir, rm, stat } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import ts from 'typescript';
import type { Browser } from 'playwright-core';
import { launchChromium, repoRoot, watchPage } from '../helpers/browser.ts';
import { serveWithCsp, watchPolicy } from '../helpers/csp-server.ts';
import { buildWithVite, buildWithWebpack, makeSite, packPackage, SITE_MAIN_TS, type PackedTarball } from '../helpers/package-site.ts';
import { tarballName } from '../../web/embed/snippets.ts';
import { largestJointMoveMetres, waitForWidgetPose } from './embed-page-probes.ts';

/**
 * Ceiling for the widget to get ready (or fail): the models stage (onnxruntime's .wasm
 * compiled, three sessions made) is nearly all of it. Measured at 110-130 s with a
 * two-thread training job on this 2-core machine (and main's dist/lib CSP test failing at
 * its 110 s there too). A ceiling, not a wait: an idle machine is ready far sooner.
 */
const READY_TIMEOUT_MS = 240_000;

let workDir = '';
let siteDir = '';
let packed: PackedTarball;
let browser: Browser;

beforeAll(async () => {
  workDir = await mkdtemp(path.join(tmpdir(), 'package-bundlers-'));
  const started = performance.now();
  packed = await packPackage(workDir);
  siteDir = path.join(workDir, 'site');
  await makeSite(siteDir, packed.tarball);
  console.log(`package built, packed and installed into the site in ${((performance.now() - started) / 1000).toFixed(1)} s`);
  browser = await launchChromium({ extraArgs: ['--autoplay-policy=no-user-gesture-required'] });
}, 180_000);

afterAll(async () => {
  await browser?.close();
  if (workDir) await rm(workDir, { recursive: true, force: true });
});

describe('the npm package', () => {
  it('npm pack holds the entry, its types, the workers, both onnxruntime .wasm builds, each model once, README, licences and changelog; nothing else', async () => {
    const root = JSON.parse(await readFile(path.join(repoRoot, 'package.json'), 'utf8')) as { version: string };
    const spec = JSON.parse(await readFile(path.join(repoRoot, 'public/models/spec.json'), 'utf8')) as { models: Record<string, { file: string; bytes: number }> };
    expect(packed.version).toBe(root.version);
    // The file the docs page's npm section tells a site to install.
    expect(path.basename(packed.tarball)).toBe(tarballName(root.version));
    const networks = Object.values(spec.models).map((m) => `models/${m.file}`);
    expect(packed.files.map((f) => f.path).sort()).toEqual(
      [
        'CHANGELOG.md',
        'LICENSE',
        'README.md',
        'THIRD_PARTY_LICENSES.md',
        'analysis.worker.js',
        'dance-anyway.d.ts',
        'dance-anyway.js',
        'features.worker.js',
        'generation.worker.js',
        'live-capture.worklet.js',
        'models/seeds.json',
        'models/spec.json',
        'ort-wasm-simd-threaded.jsep.wasm',
        'ort-wasm-simd-threaded.wasm',
        'package.json',
        'traj.worker.js',
        ...networks,
      ].sort(),
    );
    // The networks are the shipped ones, byte for byte (spec.json's sizes), once each.
    for (const m of Object.values(spec.models)) expect(packed.files.find((f) => f.path === `models/${m.file}`)?.size).toBe(m.bytes);
    const installed = JSON.parse(await readFile(path.join(siteDir, 'node_modules/dance-anyway/package.json'), 'utf8')) as Record<string, unknown>;
    expect(installed).toMatchObject({ name: 'dance-anyway', type: 'module', types: './dance-anyway.d.ts', exports: { '.': { types: './dance-anyway.d.ts', default: './dance-anyway.js' } } });
    expect(installed.dependencies).toBeUndefined();
    console.log(`dance-anyway ${packed.version}: tarball ${(packed.sizeBytes / 2 ** 20).toFixed(1)} MiB, unpacked ${(packed.unpackedBytes / 2 ** 20).toFixed(1)} MiB, ${packed.files.length} files`);
    expect(packed.sizeBytes).toBeLessThan(20 * 2 ** 20);
  });

  it("its declarations type a site's code (tag name map, attributes, event details, pose) and reject misuse", () => {
    // Scratch files in the site, compiled together in one program (the DOM's declarations
    // are the slow part; once is enough): the site's real main.ts, good code, bad code.
    const sources: Record<string, string> = {
      [path.join(siteDir, 'src/main.ts')]: SITE_MAIN_TS,
      [path.join(siteDir, 'src/good.ts')]: `import { DanceAnywayElement, type DanceAnywayAttributes, type DrawnPose } from 'dance-anyway';
const el = document.querySelector('dance-anyway');
const same: DanceAnywayElement | null = el;
el?.addEventListener('ready', (e) => console.log(e.detail.tempoBpm.toFixed(1), e.detail.backend));
el?.addEventListener('progress', (e) => console.log(e.detail.stage, e.detail.fraction));
const made = document.createElement('dance-anyway');
made.currentTime = 3;
void made.play();
const pose: DrawnPose | null = made.pose;
const wrist = pose ? pose.jointNames.indexOf('left_wrist') : -1;
console.log(pose?.timeSeconds, pose?.positionsMetres[wrist * 3 + 1]);
const attrs: DanceAnywayAttributes = { src: 'song.mp3', character: 'stick', seed: 3, controls: true };
export { same, attrs };`,
      [path.join(siteDir, 'src/bad.ts')]: `import 'dance-anyway';
const el = document.createElement('dance-anyway');
el.addEventListener('ready', (e) => console.log(e.detail.tempo));
el.currentTime = 'soon';
el.pose = null;`,
    };
    const options: ts.CompilerOptions = { strict: true, noEmit: true, target: ts.ScriptTarget.ES2022, module: ts.ModuleKind.ESNext, moduleResolution: ts.ModuleResolutionKind.Bundler, lib: ['lib.es2022.d.ts', 'lib.dom.d.ts'], types: [] };
    const host = ts.createCompilerHost(options);
    const readFile = host.readFile.bind(host);
    const fileExists = host.fileExists.bind(host);
    host.readFile = (name) => sources[path.resolve(name)] ?? readFile(name);
    host.fileExists = (name) => path.resolve(name) in sources || fileExists(name);
    const program = ts.createProgram(Object.keys(sources), options, host);
    const messages = (name: string): string[] =>
      ts.getPreEmitDiagnostics(program, program.getSourceFile(path.join(siteDir, 'src', name))).map((d) => ts.flattenDiagnosticMessageText(d.messageText, '\n'));
    expect(messages('main.ts')).toEqual([]);
    expect(messages('good.ts')).toEqual([]);
    const bad = messages('bad.ts');
    expect(bad.some((m) => /Property 'tempo' does not exist/.test(m))).toBe(true);
    expect(bad.some((m) => /'string' is not assignable to type 'number'/.test(m))).toBe(true);
    expect(bad.some((m) => /Cannot assign to 'pose' because it is a read-only property/.test(m))).toBe(true);
  }, 120_000);

  for (const bundler of ['vite', 'webpack'] as const) {
    it(`a site built by ${bundler} from the tarball gets ready and dances under the strict CSP, everything from its own origin`, async () => {
      const outDir = path.join(workDir, `dist-${bundler}`);
      const buildStarted = performance.now();
      const warnings = bundler === 'vite' ? await buildWithVite(siteDir, outDir) : await buildWithWebpack(siteDir, outDir);
      console.log(`${bundler} build: ${((performance.now() - buildStarted) / 1000).toFixed(1)} s`);
      expect(warnings).toEqual([]);
      // The bundler emitted the workers, both .wasm builds and the networks into the site's build.
      const emitted = await readdir(outDir, { recursive: true });
      expect(emitted.filter((f) => f.endsWith('.wasm'))).toHaveLength(2);
      expect(emitted.filter((f) => f.endsWith('.onnx'))).toHaveLength(3);

      const server = await serveWithCsp(outDir);
      const context = await browser.newContext();
      try {
        const policy = await watchPolicy(context);
        const page = await context.newPage();
        const problems = watchPage(page);
        await page.goto(server.url, { timeout: 60_000 });
        type SiteEvent = { type: string; detail: unknown; atMs: number };
        const events = (): Promise<SiteEvent[]> => page.evaluate(() => (window as unknown as { __events: SiteEvent[] }).__events);
        await page
          .waitForFunction(() => (window as unknown as { __events?: { type: string }[] }).__events?.some((e) => e.type === 'ready' || e.type === 'error'), undefined, { timeout: READY_TIMEOUT_MS, polling: 250 })
          .catch(async (error: unknown) => {
            throw new Error(`the ${bundler} site's widget was neither ready nor failed; its events so far: ${JSON.stringify(await events())}: ${String(error)}`);
          });
        console.log(`${bundler} site: ${(await events()).map((e) => `${e.type === 'progress' ? String(e.detail) : e.type} ${e.atMs} ms`).join(', ')}`);
        expect((await events()).filter((e) => e.type === 'error')).toEqual([]);
        const ready = (await events()).find((e) => e.type === 'ready')?.detail as { backend?: string } | undefined;
        expect(ready).toMatchObject({ durationSeconds: 8, seed: 5, backend: expect.stringMatching(/^(wasm|webgpu)$/) });

        // It dances: a joint moves while the song plays (the element's pose, as drawn).
        await page.evaluate(async () => {
          const widget = document.getElementById('w') as HTMLElement & { pause(): void; play(): Promise<void>; currentTime: number };
          widget.pause();
          widget.currentTime = 0;
          await widget.play();
        });
        const first = await waitForWidgetPose(page, 'w', 0.3);
        const later = await waitForWidgetPose(page, 'w', first.timeSeconds + 1);
        expect(first.jointNames).toContain('left_wrist');
        expect(first.positionsMetres.every(Number.isFinite)).toBe(true);
        expect(largestJointMoveMetres(first, later), `a joint moved from ${first.timeSeconds} s to ${later.timeSeconds} s`).toBeGreaterThan(0.05);

        const origin = server.url.replace(/\/$/, '');
        expect(policy.violations).toEqual([]);
        expect(problems.list).toEqual([]);
        expect(server.notFound).toEqual([]);
        // Its three workers run (generation, analysis, and the analysis worker's feature worker), each emitted by the site's bundler.
        expect(page.workers(), page.workers().map((w) => w.url()).join(', ')).toHaveLength(3);
        expect(policy.thirdParty(origin)).toEqual([]);
        // The networks and the .wasm were fetched from the build's own files.
        const fetched = policy.requests.map((url) => new URL(url).pathname);
        expect(fetched.filter((p) => p.endsWith('.onnx'))).toHaveLength(3);
        // One .wasm, the build the backend needs: the plain WASM one without WebGPU (known by
        // its size: webpack names emitted files by hash).
        const wasmFetched = fetched.filter((p) => p.endsWith('.wasm'));
        expect(wasmFetched).toHaveLength(1);
        const wanted = ready?.backend === 'webgpu' ? 'ort-wasm-simd-threaded.jsep.wasm' : 'ort-wasm-simd-threaded.wasm';
        const wantedBytes = (await stat(path.join(repoRoot, 'node_modules/onnxruntime-web/dist', wanted))).size;
        expect((await stat(path.join(outDir, decodeURIComponent(wasmFetched[0])))).size, `${wasmFetched[0]} is ${wanted}`).toBe(wantedBytes);
      } finally {
        await context.close();
        await server.close();
      }
    }, READY_TIMEOUT_MS + 120_000);
  }
});
