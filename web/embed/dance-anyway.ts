// The library's entry (dist/lib/dance-anyway.js): one <script type="module"> tag on a
// page defines <dance-anyway>. The workers and onnxruntime's .wasm load beside it.
import { defineDanceAnyway } from './element.ts';

export { DanceAnywayElement, defineDanceAnyway } from './element.ts';
export type { DanceAnywayEventMap, DanceErrorDetail, DanceProgressDetail, DanceReadyDetail, DanceReadyState } from './events.ts';

defineDanceAnyway();
