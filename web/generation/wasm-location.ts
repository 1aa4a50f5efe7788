// Where onnxruntime's .wasm is, where the build knows better than onnxruntime-web itself.
// Here (the app, dist/lib, Node): undefined, and onnxruntime-web loads the .wasm its own
// bundle names, which Vite resolves. The npm package build (scripts/build-package.ts)
// puts wasm-location.package.ts in this module's place.
export const ORT_WASM_URL: string | undefined = undefined;
