// The npm package's wasm-location.ts: each .wasm beside the generation worker, written as
// new URL(literal, import.meta.url) so the site's bundler emits both files and puts their
// final URLs here. webpack needs it: it makes import.meta.url a build-time file: URL, from
// which onnxruntime-web would try to load its glue code off the disk instead.
import type { OrtBuild } from './wasm-location.ts';

export type { OrtBuild };

export const ORT_WASM_URLS: Readonly<Partial<Record<OrtBuild, string>>> = {
  jsep: new URL('./ort-wasm-simd-threaded.jsep.wasm', import.meta.url).href,
  plain: new URL('./ort-wasm-simd-threaded.wasm', import.meta.url).href,
};
