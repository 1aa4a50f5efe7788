// Builds the npm package of the <dance-anyway> widget into dist/package/ (or the folder
// given as the first argument), ready for `npm pack` there:
//
//   dance-anyway.js         ES module entry (three.js, meyda... inside: no dependencies)
//   dance-anyway.d.ts       the element's types (packages/dance-anyway/dance-anyway.d.ts)
//   generation.worker.js    the networks' worker, onnxruntime-web inside
//   analysis.worker.js      the audio analysis worker
//   features.worker.js      its feature worker (started by analysis.worker.js)
//   traj.worker.js          the trajectory network's worker (started by generation.worker.js)
//   ort-wasm-simd-threaded.jsep.wasm   onnxruntime's WebAssembly with WebGPU (and WASM)
//   ort-wasm-simd-threaded.wasm        onnxruntime's plain WASM build (no WebGPU adapter)
//   models/                 spec.json, seeds.json and the three networks
//   package.json README.md LICENSE CHANGELOG.md THIRD_PARTY_LICENSES.md
//
// esbuild, not Vite: it leaves `new Worker(new URL('./x.js', import.meta.url))` and
// `new URL('./file', import.meta.url)` as written, which is the form the site's own
// bundler looks for to emit the workers, the .wasm and the models. Vite would turn them
// into hashed paths of its own that no other bundler recognises.
//
// The version is the root package.json's: the app's and the package's are one number.
import { build, type Plugin } from 'esbuild';
import { copyFile, mkdir, readFile, readdir, rm, stat, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const packageSource = path.join(repoRoot, 'packages/dance-anyway');
/**
 * onnxruntime-web's bundles (onnx.ts imports the plain one when WebGPU is not used: a
 * third of the JSEP one's compile, docs/JOURNEY.md) and the .wasm each loads.
 */
const ORT_BUNDLES = Object.freeze([
  { bundle: 'ort.bundle.min.mjs', wasm: 'ort-wasm-simd-threaded.jsep.wasm' },
  { bundle: 'ort.wasm.bundle.min.mjs', wasm: 'ort-wasm-simd-threaded.wasm' },
]);
const WASM_FILES = ORT_BUNDLES.map((b) => b.wasm);
/** `text` as a regular expression source that matches it literally. */
const literal = (text: string): string => text.replace(/[.*+?^${}()|[\]\\]/g, '\\$&');
/** The widget's workers: source (the URL its client writes) → file in the package. */
const WORKERS = Object.freeze({
  'generation.worker': 'web/generation/generation.worker.ts',
  'analysis.worker': 'web/audio/analysis.worker.ts',
  'features.worker': 'web/audio/features.worker.ts',
  'traj.worker': 'web/generation/traj.worker.ts',
});
/** The bundle that starts each worker (the feature worker is the analysis worker's own). */
const STARTED_BY: Readonly<Record<keyof typeof WORKERS, string>> = Object.freeze({
  'generation.worker': 'dance-anyway.js',
  'analysis.worker': 'dance-anyway.js',
  'features.worker': 'analysis.worker.js',
  'traj.worker': 'generation.worker.js',
});
const WORKER_URL = /new URL\((['"])\.\/([\w-]+\.worker)\.ts\1, import\.meta\.url\)/g;
/** Modules the page loads by URL (Vite's `./x.ts?worker&url`): source → file in the package. */
const URL_MODULES = Object.freeze({
  'live-capture.worklet': 'web/audio/live-capture.worklet.ts',
});

/** `./widget.css?inline` (a Vite import) as the stylesheet's text. */
const inlineCss: Plugin = {
  name: 'inline-css',
  setup(b) {
    b.onResolve({ filter: /\.css\?inline$/ }, (args) => ({ path: path.resolve(args.resolveDir, args.path.replace(/\?inline$/, '')), namespace: 'inline-css' }));
    b.onLoad({ filter: /.*/, namespace: 'inline-css' }, async (args) => ({ contents: await readFile(args.path, 'utf8'), loader: 'text' }));
  },
};

/**
 * `import url from './x.ts?worker&url'` (the live mode's AudioWorklet) becomes the URL of
 * './x.js', built beside the entry, written as `new URL('./x.js', import.meta.url)` so the
 * site's bundler emits it as it emits the workers.
 */
const moduleUrls: Plugin = {
  name: 'module-urls',
  setup(b) {
    b.onResolve({ filter: /\?worker&url$/ }, (args) => {
      const name = path.basename(args.path.replace(/\?worker&url$/, ''), '.ts');
      if (!(name in URL_MODULES)) throw new Error(`${args.importer}: ${args.path} is not in build-package.ts URL_MODULES`);
      return { path: name, namespace: 'module-url' };
    });
    b.onLoad({ filter: /.*/, namespace: 'module-url' }, (args) => ({
      contents: `export default new URL('./${args.path}.js', import.meta.url).href;`,
      loader: 'js',
    }));
  },
};

/**
 * The clients' `new URL('./x.worker.ts', import.meta.url)` become './x.worker.js': the
 * workers are built as files beside the entry, so the URL is right relative to it.
 */
const workerUrls: Plugin = {
  name: 'worker-urls',
  setup(b) {
    b.onLoad({ filter: /[\\/]web[\\/].*\.ts$/ }, async (args) => {
      const source = await readFile(args.path, 'utf8');
      const contents = source.replace(WORKER_URL, (_match, _quote: string, name: string) => {
        if (!(name in WORKERS)) throw new Error(`${args.path}: worker ${name}.ts is not in build-package.ts WORKERS`);
        return `new URL('./${name}.js', import.meta.url)`;
      });
      return { contents, loader: 'ts' };
    });
  },
};

/**
 * onnxruntime-web's bundles ask `import.meta.url > "file:"` to tell Node, where each names
 * its own file in `new URL("ort.bundle.min.mjs", import.meta.url)`. In a browser package
 * that is dead code, but a site's bundler still sees the URL and fails to resolve it
 * (webpack), and webpack's build-time file: import.meta.url would even take the branch.
 * So the test becomes false and the dead self-reference a plain import.meta.url.
 */
const ortPatches = (bundle: string): readonly { pattern: RegExp; replacement: string; count: number }[] => [
  { pattern: /import\.meta\.url>"file:"&&import\.meta\.url<"file;"/g, replacement: 'false', count: 2 },
  { pattern: new RegExp(`(new [\\w$]{1,3}\\()"${literal(bundle)}",(import\\.meta\\.url\\))`, 'g'), replacement: '$1$2', count: 2 },
];
const browserOnlyOrt: Plugin = {
  name: 'browser-only-ort',
  setup(b) {
    b.onLoad({ filter: /[\\/]onnxruntime-web[\\/]dist[\\/]ort(\.wasm)?\.bundle\.min\.mjs$/ }, async (args) => {
      let contents = await readFile(args.path, 'utf8');
      for (const { pattern, replacement, count } of ortPatches(path.basename(args.path))) {
        const found = contents.match(pattern)?.length ?? 0;
        if (found !== count) throw new Error(`${args.path}: expected ${count} matches of ${pattern}, found ${found}: onnxruntime-web changed; check build-package.ts`);
        contents = contents.replace(pattern, replacement);
      }
      return { contents, loader: 'js' };
    });
  },
};

/** web/generation/wasm-location.ts → its package variant (see there). */
const packageWasmLocation: Plugin = {
  name: 'package-wasm-location',
  setup(b) {
    b.onResolve({ filter: /[\\/]wasm-location\.ts$/ }, (args) => ({ path: path.resolve(args.resolveDir, args.path.replace(/\.ts$/, '.package.ts')) }));
  },
};

interface SpecFiles {
  readonly models: Readonly<Record<string, { readonly file: string }>>;
}

/** spec.json, seeds.json and each network spec.json names; the entry must list the same. */
async function modelFiles(): Promise<string[]> {
  const spec = JSON.parse(await readFile(path.join(repoRoot, 'public/models/spec.json'), 'utf8')) as SpecFiles;
  const files = ['spec.json', 'seeds.json', ...Object.values(spec.models).map((m) => m.file)];
  const entry = await readFile(path.join(repoRoot, 'web/embed/package-entry.ts'), 'utf8');
  const listed = [...entry.matchAll(/'([\w.-]+)': new URL\('\.\/models\/\1', import\.meta\.url\)/g)].map((m) => m[1]);
  if ([...listed].sort().join() !== [...files].sort().join()) {
    throw new Error(`web/embed/package-entry.ts lists the model files ${listed.join(', ')}; public/models/spec.json needs ${files.join(', ')}. Update the entry.`);
  }
  return files;
}

async function packageJson(): Promise<string> {
  const root = JSON.parse(await readFile(path.join(repoRoot, 'package.json'), 'utf8')) as { version: string; license: string };
  const template = JSON.parse(await readFile(path.join(packageSource, 'package.template.json'), 'utf8')) as Record<string, unknown>;
  return `${JSON.stringify({ ...template, version: root.version, license: root.license }, null, 2)}\n`;
}

interface PackageInfo {
  readonly name: string;
  readonly version: string;
  readonly license?: string;
  readonly author?: string | { readonly name?: string };
}

/** THIRD_PARTY_LICENSES.md: every npm package esbuild put into the bundles, with its licence text. */
async function thirdPartyNotices(inputs: readonly string[]): Promise<string> {
  const folders = new Set<string>();
  for (const input of inputs) {
    const match = /^(.*node_modules\/(?:@[^/]+\/)?[^/]+)\//.exec(input);
    if (match) folders.add(match[1]);
  }
  const sections: string[] = [];
  for (const folder of [...folders].sort()) {
    const info = JSON.parse(await readFile(path.join(repoRoot, folder, 'package.json'), 'utf8')) as PackageInfo;
    const licenceFile = (await readdir(path.join(repoRoot, folder))).find((f) => /^licen[cs]e/i.test(f));
    const author = typeof info.author === 'string' ? info.author : info.author?.name;
    const text = licenceFile
      ? (await readFile(path.join(repoRoot, folder, licenceFile), 'utf8')).trim()
      : `(The package ships no licence file; its package.json says ${info.license ?? 'nothing'}${author ? `, author ${author}` : ''}.)`;
    sections.push(`## ${info.name} ${info.version} (${info.license ?? 'no licence field'})\n\n\`\`\`\n${text}\n\`\`\`\n`);
  }
  return `# Third-party software in this package\n\nThe bundles (dance-anyway.js and the workers) include these npm packages.\n\n${sections.join('\n')}`;
}

export interface PackageBuild {
  readonly outDir: string;
  /** Every file of the package, relative to outDir, with its size. */
  readonly files: readonly { readonly path: string; readonly bytes: number }[];
}

export async function buildPackage(outDir = path.join(repoRoot, 'dist/package')): Promise<PackageBuild> {
  const models = await modelFiles();
  await rm(outDir, { recursive: true, force: true });
  await mkdir(path.join(outDir, 'models'), { recursive: true });
  const result = await build({
    absWorkingDir: repoRoot,
    metafile: true,
    entryPoints: { 'dance-anyway': 'web/embed/package-entry.ts', ...WORKERS, ...URL_MODULES },
    outdir: outDir,
    bundle: true,
    format: 'esm',
    platform: 'browser',
    target: 'es2022',
    // Not minified: the site's bundler minifies, and its errors stay readable meanwhile.
    minify: false,
    minifySyntax: true,
    legalComments: 'eof',
    define: { 'process.env.NODE_ENV': '"production"' },
    plugins: [inlineCss, moduleUrls, workerUrls, browserOnlyOrt, packageWasmLocation],
    logLevel: 'warning',
  });
  for (const wasm of WASM_FILES) await copyFile(path.join(repoRoot, 'node_modules/onnxruntime-web/dist', wasm), path.join(outDir, wasm));
  for (const file of models) await copyFile(path.join(repoRoot, 'public/models', file), path.join(outDir, 'models', file));
  await copyFile(path.join(packageSource, 'dance-anyway.d.ts'), path.join(outDir, 'dance-anyway.d.ts'));
  await copyFile(path.join(packageSource, 'README.md'), path.join(outDir, 'README.md'));
  await copyFile(path.join(repoRoot, 'LICENSE'), path.join(outDir, 'LICENSE'));
  await copyFile(path.join(repoRoot, 'CHANGELOG.md'), path.join(outDir, 'CHANGELOG.md'));
  await writeFile(path.join(outDir, 'package.json'), await packageJson());
  await writeFile(path.join(outDir, 'THIRD_PARTY_LICENSES.md'), await thirdPartyNotices(Object.keys(result.metafile.inputs)));

  // What the site's bundler will look for must be there, written as it looks for it.
  const entry = await readFile(path.join(outDir, 'dance-anyway.js'), 'utf8');
  for (const [name, starter] of Object.entries(STARTED_BY)) {
    const code = starter === 'dance-anyway.js' ? entry : await readFile(path.join(outDir, starter), 'utf8');
    if (!code.includes(`new Worker(new URL("./${name}.js", import.meta.url)`)) throw new Error(`${starter} does not start ./${name}.js as new Worker(new URL(...))`);
  }
  if (/\.worker\.ts/.test(entry)) throw new Error('dance-anyway.js still names a .worker.ts source');
  for (const name of Object.keys(URL_MODULES)) {
    if (!entry.includes(`new URL("./${name}.js", import.meta.url)`)) throw new Error(`dance-anyway.js does not name ./${name}.js as new URL(...)`);
  }
  const worker = await readFile(path.join(outDir, 'generation.worker.js'), 'utf8');
  for (const { bundle, wasm } of ORT_BUNDLES) {
    // As a URL, not the module's name in esbuild's wrapper for the runtime's dynamic import.
    if (new RegExp(`"${literal(bundle)}",\\s*import\\.meta\\.url`).test(worker)) throw new Error(`generation.worker.js still names ${bundle} in code: a site bundler would try to resolve it`);
    if (!worker.includes(`new URL("./${wasm}", import.meta.url)`)) throw new Error(`generation.worker.js does not set wasmPaths to ./${wasm} (wasm-location.package.ts)`);
    if (!worker.includes(`new URL("${wasm}", import.meta.url)`)) throw new Error(`generation.worker.js no longer loads ${wasm} with new URL(): onnxruntime-web changed; check the package`);
  }

  const names = ['package.json', 'README.md', 'LICENSE', 'CHANGELOG.md', 'THIRD_PARTY_LICENSES.md', 'dance-anyway.js', 'dance-anyway.d.ts', ...WASM_FILES, ...Object.keys(WORKERS).map((n) => `${n}.js`), ...models.map((m) => `models/${m}`)];
  const files = await Promise.all(names.map(async (name) => ({ path: name, bytes: (await stat(path.join(outDir, name))).size })));
  return { outDir, files };
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const out = process.argv[2] ? path.resolve(process.argv[2]) : undefined;
  const { outDir, files } = await buildPackage(out);
  const total = files.reduce((sum, f) => sum + f.bytes, 0);
  for (const f of files) console.log(`${(f.bytes / 1024).toFixed(1).padStart(10)} kB  ${f.path}`);
  console.log(`${(total / 1024 / 1024).toFixed(1).padStart(10)} MB  in ${path.relative(process.cwd(), outDir) || '.'} (npm pack there makes the tarball)`);
}
