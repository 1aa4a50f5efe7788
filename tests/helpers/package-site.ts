// A site developer's view of the npm package: build it (scripts/build-package.ts), pack
// it with `npm pack`, install the tarball into a scratch site with npm (offline: the
// package has no dependencies), and build that site with Vite or webpack as its own
// bundler would, from its own node_modules.
import { execFile } from 'node:child_process';
import { copyFile, mkdir, readdir, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { promisify } from 'node:util';
import { build as viteBuild, createLogger } from 'vite';
import webpack from 'webpack';
import { buildPackage } from '../../scripts/build-package.ts';
import { encodeMp3, longSong, renderSong } from '../../scripts/songs/index.ts';

const run = promisify(execFile);

/** What `npm pack --json` says about the tarball. */
export interface PackedTarball {
  readonly tarball: string;
  readonly sizeBytes: number;
  readonly unpackedBytes: number;
  readonly files: readonly { readonly path: string; readonly size: number }[];
  readonly version: string;
}

/** Builds the package into `workDir/package` and packs it into `workDir`. */
export async function packPackage(workDir: string): Promise<PackedTarball> {
  const { outDir } = await buildPackage(path.join(workDir, 'package'));
  const { stdout } = await run('npm', ['pack', '--json', '--pack-destination', workDir], { cwd: outDir, maxBuffer: 16 << 20 });
  const [info] = JSON.parse(stdout) as { filename: string; size: number; unpackedSize: number; files: { path: string; size: number }[]; version: string }[];
  return { tarball: path.join(workDir, info.filename), sizeBytes: info.size, unpackedBytes: info.unpackedSize, files: info.files, version: info.version };
}

// The page's own code: an external module (the CSP forbids inline script), typed by the
// package's declarations (tests type-check it), recording the widget's events.
export const SITE_MAIN_TS = `import 'dance-anyway';
import type { DanceReadyDetail } from 'dance-anyway';

// Each event with the page's clock, milliseconds: a timeout then says which stage was slow.
const events: { type: string; detail: unknown; atMs: number }[] = [];
const record = (type: string, detail: unknown): void => void events.push({ type, detail, atMs: Math.round(performance.now()) });
(window as unknown as { __events: typeof events }).__events = events;
const widget = document.querySelector('dance-anyway');
if (!widget) throw new Error('no <dance-anyway> on the page');
widget.addEventListener('ready', (event) => {
  const detail: DanceReadyDetail = event.detail;
  record('ready', detail);
});
widget.addEventListener('error', (event) => record('error', { message: event.detail.message }));
widget.addEventListener('progress', (event) => {
  const last = events[events.length - 1];
  // One entry per stage: its first report.
  if (last?.type !== 'progress' || last.detail !== event.detail.stage) record('progress', event.detail.stage);
});
`;

const SITE_CSS = 'dance-anyway { display: block; width: 320px; height: 240px; }\n';

function siteHtml(script: string, stylesheet: string): string {
  return `<!doctype html><html lang="en"><head><meta charset="utf-8"><title>A site</title><link rel="icon" href="data:,">
<link rel="stylesheet" href="${stylesheet}"></head><body>
<h1>A site that installed dance-anyway</h1>
<dance-anyway id="w" src="/song.mp3" seed="5" controls></dance-anyway>
<script type="module" src="${script}"></script>
</body></html>
`;
}

/** A scratch site with the tarball installed (`npm install <tarball>`, offline). */
export async function makeSite(siteDir: string, tarball: string): Promise<void> {
  await mkdir(path.join(siteDir, 'src'), { recursive: true });
  await mkdir(path.join(siteDir, 'public'), { recursive: true });
  await writeFile(path.join(siteDir, 'package.json'), `${JSON.stringify({ name: 'scratch-site', private: true, type: 'module' }, null, 2)}\n`);
  await writeFile(path.join(siteDir, 'src/main.ts'), SITE_MAIN_TS);
  await writeFile(path.join(siteDir, 'public/site.css'), SITE_CSS);
  await writeFile(path.join(siteDir, 'index.html'), siteHtml('/src/main.ts', '/site.css'));
  const song = renderSong(longSong(8, { seed: 3 }));
  await writeFile(path.join(siteDir, 'public/song.mp3'), await encodeMp3(song.channels, song.sampleRateHz, { bitrateKbps: 128 }));
  await run('npm', ['install', '--offline', '--no-audit', '--no-fund', '--no-save', tarball], { cwd: siteDir });
}

/** `vite build` of the site with no config of its own: what a fresh Vite app does. Returns Vite's warnings. */
export async function buildWithVite(siteDir: string, outDir: string): Promise<string[]> {
  const warnings: string[] = [];
  const logger = createLogger('warn', { allowClearScreen: false });
  logger.warn = (message) => void warnings.push(message);
  logger.warnOnce = logger.warn;
  await viteBuild({ root: siteDir, configFile: false, logLevel: 'warn', customLogger: logger, build: { outDir, emptyOutDir: true } });
  // The site's own size budget is its business (the widget is one large chunk by design);
  // the plugin timings table is Vite's note on its build speed, not about the input.
  return warnings.filter((w) => !/Some chunks are larger than|\[PLUGIN_TIMINGS\]/.test(w));
}

/**
 * webpack 5 in production mode with a plain config: an entry and an output folder. The
 * page's .ts is transpiled by TypeScript first (a site would add ts-loader; which loader
 * is beside the point). Minifying is off: it multiplies the build time by about eight
 * and changes nothing the test looks at. Returns webpack's errors and warnings.
 */
export async function buildWithWebpack(siteDir: string, outDir: string): Promise<string[]> {
  const ts = await import('typescript');
  const source = ts.transpileModule(SITE_MAIN_TS, { compilerOptions: { module: ts.ModuleKind.ESNext, target: ts.ScriptTarget.ES2022 } }).outputText;
  await writeFile(path.join(siteDir, 'src/main.js'), source);
  const compiler = webpack({
    mode: 'production',
    context: siteDir,
    entry: './src/main.js',
    output: { path: outDir, filename: 'main.js', clean: true },
    optimization: { minimize: false },
    performance: { hints: false },
    infrastructureLogging: { level: 'error' },
  });
  const stats = await new Promise<webpack.Stats>((resolve, reject) => {
    compiler.run((error, result) => (error || !result ? reject(error ?? new Error('webpack gave no stats')) : resolve(result)));
  });
  await new Promise<void>((resolve) => compiler.close(() => resolve()));
  const json = stats.toJson({ all: false, errors: true, warnings: true });
  const problems = [...(json.errors ?? []), ...(json.warnings ?? [])].map((p) => `${p.moduleName ?? ''}: ${p.message}`);
  for (const file of await readdir(path.join(siteDir, 'public'))) {
    await copyFile(path.join(siteDir, 'public', file), path.join(outDir, file));
  }
  await writeFile(path.join(outDir, 'index.html'), siteHtml('/main.js', '/site.css'));
  return problems;
}
