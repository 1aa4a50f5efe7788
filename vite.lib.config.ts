// The library build: dist/lib/dance-anyway.js, one ES module that defines <dance-anyway>,
// with its two workers and onnxruntime's .wasm in dist/lib/assets/ beside it.
// `npm run build` runs it after the app build (which empties dist/).
//
// Not Vite's build.lib mode: that inlines every asset as base64 (28 MB of .wasm inside the
// worker) and leaves process.env in three.js; a plain build with a JS entry does neither.
// base './' makes every URL relative to the script, so the folder can be served anywhere.
import { defineConfig } from 'vite';

export default defineConfig({
  root: 'web',
  base: './',
  publicDir: false,
  worker: { format: 'es' },
  build: {
    outDir: '../dist/lib',
    emptyOutDir: true,
    target: 'es2022',
    // The widget (three.js + the character and render modules) is one script by design.
    chunkSizeWarningLimit: 2000,
    rollupOptions: {
      input: { 'dance-anyway': 'embed/dance-anyway.ts' },
      // Keeps the entry's exports: the page may import DanceAnywayElement from it.
      preserveEntrySignatures: 'exports-only',
      output: {
        format: 'es',
        entryFileNames: '[name].js',
        chunkFileNames: 'assets/[name]-[hash].js',
        assetFileNames: 'assets/[name]-[hash][extname]',
      },
    },
  },
});
