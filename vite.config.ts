import { defineConfig } from 'vitest/config';

// One config for the app (vite), the library build and the tests (vitest projects).
export default defineConfig({
  root: 'web',
  publicDir: '../public',
  server: { port: 5173, strictPort: false, host: '127.0.0.1' },
  preview: { port: 4173, host: '127.0.0.1' },
  build: { outDir: '../dist', emptyOutDir: true, target: 'es2022' },
  worker: { format: 'es' },
  // meyda and fft.js (CommonJS, used by the audio worker) are pre-bundled at start-up, so a
  // first page load does not discover them and reload mid-test.
  optimizeDeps: { exclude: ['onnxruntime-web'], include: ['meyda', 'fft.js'] },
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
