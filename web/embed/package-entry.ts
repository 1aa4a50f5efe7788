// The npm package's entry (`import 'dance-anyway'`): the same <dance-anyway> as the
// script-tag library, with its default models being files inside the package. Each is
// written `new URL('./models/…', import.meta.url)`, as are the workers (client.ts files)
// and onnxruntime's .wasm (inside the generation worker), so a site's bundler (Vite,
// webpack, Rollup, Parcel) finds and emits every one. scripts/build-package.ts builds it
// with esbuild, which leaves those URLs as written, and checks this list against spec.json.
import { useBundledModels } from './default-models.ts';
import { defineDanceAnyway } from './element.ts';

export { DanceAnywayElement, defineDanceAnyway } from './element.ts';
export type { DanceAnywayEventMap, DanceErrorDetail, DanceProgressDetail, DanceReadyDetail, DanceReadyState } from './events.ts';
export type { WidgetStage } from './dance-loader.ts';
export type { DrawnPose } from '../render/dance-view.ts';
export type { WidgetAttribute } from './options.ts';

useBundledModels({
  'spec.json': new URL('./models/spec.json', import.meta.url).href,
  'seeds.json': new URL('./models/seeds.json', import.meta.url).href,
  'bps.onnx': new URL('./models/bps.onnx', import.meta.url).href,
  'rps.onnx': new URL('./models/rps.onnx', import.meta.url).href,
  'traj.onnx': new URL('./models/traj.onnx', import.meta.url).href,
});
defineDanceAnyway();
