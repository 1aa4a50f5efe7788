// Where onnxruntime's .wasm files are, where the build knows better than onnxruntime-web
// itself. Here (the app, dist/lib, Node): none, and each onnxruntime-web bundle loads the
// .wasm it names itself, which Vite resolves. The npm package build
// (scripts/build-package.ts) puts wasm-location.package.ts in this module's place.

/** The two builds onnx.ts loads: 'jsep' (WebGPU and WASM), 'plain' (WASM alone). */
export type OrtBuild = 'jsep' | 'plain';

export const ORT_WASM_URLS: Readonly<Partial<Record<OrtBuild, string>>> = {};
