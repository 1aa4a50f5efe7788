import { defineConfig } from 'vitest/config';
import { fileURLToPath } from 'node:url';
import { precachePlugin } from './web/offline/precache-plugin.ts';
import { precompressedPlugin } from './web/build/precompressed-plugin.ts';

const fromRoot = (relative: string): string => fileURLToPath(new URL(relative, import.meta.url));

// One config for the app (vite), the library build and the tests (vitest projects).
export default defineConfig({
  root: 'web',
  publicDir: '../public',
  server: { port: 5173, strictPort: false, host: '127.0.0.1' },
  preview: { port: 4173, host: '127.0.0.1' },
  build: {
    outDir: '../dist',
    emptyOutDir: true,
    target: 'es2022',
    // The app, the iframe embed page and the embed docs (the library: vite.lib.config.ts).
    rollupOptions: { input: { index: fromRoot('web/index.html'), embed: fromRoot('web/embed.html'), docs: fromRoot('web/docs.html') } },
  },
  // dist/sw.js: precaches the build, the models and the demo song for offline use; the .wasm
  // and .onnx files are gzipped once here and sent as they are by `vite preview`.
  plugins: [precachePlugin({ serviceWorkerEntry: fromRoot('web/offline/sw.ts'), publicDir: fromRoot('public') }), precompressedPlugin()],
  worker: { format: 'es' },
  // Every browser dependency is pre-bundled at start-up (and every page scanned), so a first
  // page load on a fresh clone never discovers one late and reloads mid-test (Vite's 504
  // "Outdated Optimize Dep"). onnxruntime-web stays out (both builds): its wasm is served as a file.
  optimizeDeps: {
    exclude: ['onnxruntime-web', 'onnxruntime-web/wasm'],
    entries: ['**/*.html'],
    include: [
      'meyda',
      'fft.js',
      'three',
      '@pixiv/three-vrm',
      'three/examples/jsm/controls/OrbitControls.js',
      'three/examples/jsm/exporters/GLTFExporter.js',
      'three/examples/jsm/loaders/GLTFLoader.js',
    ],
  },
  test: {
    root: '.',
    projects: [
      {
        extends: true,
        test: {
          name: 'unit',
          include: ['tests/unit/**/*.test.ts'],
          environment: 'node',
          testTimeout: 60_000,
        },
      },
      {
        extends: true,
        test: {
          name: 'browser',
          include: ['tests/browser/**/*.test.ts'],
          environment: 'node',
          testTimeout: 120_000,
          hookTimeout: 120_000,
          // One Chromium at a time: the machine has two cores.
          fileParallelism: false,
        },
      },
    ],
  },
});
