// What <dance-anyway> reports: the details of its events and its loading state. Apart
// from the element so that pages and the npm package's declarations can name them.
import type { WidgetStage } from './dance-loader.ts';
import type { DanceAnywayElement } from './element.ts';

export interface DanceProgressDetail {
  readonly stage: WidgetStage;
  /** How far this stage is, 0..1. */
  readonly fraction: number;
}
export interface DanceReadyDetail {
  readonly durationSeconds: number;
  readonly tempoBpm: number;
  readonly seed: number;
  readonly backend: 'webgpu' | 'wasm';
}
export interface DanceErrorDetail {
  readonly message: string;
}
export type DanceReadyState = 'idle' | 'loading' | 'ready' | 'error';

/** The element's events (and the ones every element has), for addEventListener's types. */
export interface DanceAnywayEventMap extends Omit<HTMLElementEventMap, 'progress' | 'error' | 'ended'> {
  progress: CustomEvent<DanceProgressDetail>;
  ready: CustomEvent<DanceReadyDetail>;
  error: CustomEvent<DanceErrorDetail>;
  ended: CustomEvent<null>;
}

declare global {
  interface HTMLElementTagNameMap {
    'dance-anyway': DanceAnywayElement;
  }
}
