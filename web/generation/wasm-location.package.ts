// The npm package's wasm-location.ts: the .wasm beside the generation worker, written as
// new URL(literal, import.meta.url) so the site's bundler emits it and puts its final URL
// here. webpack needs it: it makes import.meta.url a build-time file: URL, from which
// onnxruntime-web would try to load its glue code off the disk instead.
export const ORT_WASM_URL: string | undefined = new URL('./ort-wasm-simd-threaded.jsep.wasm', import.meta.url).href;
