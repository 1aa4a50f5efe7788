// Types of the dance-anyway package: the <dance-anyway> element, its attributes and its
// events. tests/unit/embed/package-types.test.ts fails when they drift from
// web/embed/element.ts, the element itself.

/** The attributes the element reads; every change is applied at once. */
export interface DanceAnywayAttributes {
  /** URL of the song (MP3, WAV, Ogg, FLAC, M4A); another site's file must allow yours with CORS. */
  src?: string;
  /** 'default', 'stick', or the URL of a humanoid .glb / .gltf / .vrm file. */
  character?: 'default' | 'stick' | (string & {});
  /** Whole number 0–2147483647: the same song and seed give the same dance. Default 0. */
  seed?: number | string;
  /**
   * Beat edits: the `edits=` value of an app link (like "120d4567.130m"), the dance as the
   * app's Choreograph card left it for this song and seed.
   */
  edits?: string;
  /** Present: start playing when ready (a Play button shows where the browser needs a click first). */
  autoplay?: boolean | '';
  /** Present: play/pause, a seek bar and the time. */
  controls?: boolean | '';
  /**
   * Present: a Listen button. Pressed, it asks for the microphone and the dancer dances to
   * the music playing in the room (tempo and beat shown); nothing is recorded or sent.
   */
  listen?: boolean | '';
  /**
   * URL of a folder holding spec.json, seeds.json and the .onnx networks. Default: the
   * models inside this package, which your bundler emits with the rest.
   */
  models?: string;
}
export type WidgetAttribute = keyof DanceAnywayAttributes;

/** The loading stages, in the order they run for a song. */
export type WidgetStage = 'models' | 'fetching' | 'decoding' | 'analysing' | 'generating';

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
  /** What went wrong and what to check, in plain words. */
  readonly message: string;
}
export type DanceReadyState = 'idle' | 'loading' | 'ready' | 'error';

/** The dancer as drawn in one frame. */
export interface DrawnPose {
  /** Song time the frame shows, seconds. */
  readonly timeSeconds: number;
  /** Joint names in the order of positionsMetres ('left_wrist', 'right_toe', …). */
  readonly jointNames: readonly string[];
  /** (joints × 3) world positions, metres, Y up, on the character's floor and scale. */
  readonly positionsMetres: Float32Array;
}

/** The element's events (and the ones every element has), for addEventListener's types. */
export interface DanceAnywayEventMap extends Omit<HTMLElementEventMap, 'progress' | 'error' | 'ended'> {
  /** Loading goes on: `stage` and how far it is. */
  progress: CustomEvent<DanceProgressDetail>;
  /** The dance can play (the rest of it keeps generating). */
  ready: CustomEvent<DanceReadyDetail>;
  error: CustomEvent<DanceErrorDetail>;
  /** The song played to its end. */
  ended: CustomEvent<null>;
}

export declare class DanceAnywayElement extends HTMLElement {
  static readonly observedAttributes: readonly WidgetAttribute[];
  /** Where loading stands: 'ready' once a dance can play (it may still be growing). */
  get readyState(): DanceReadyState;
  get paused(): boolean;
  /** The song's length, seconds (0 before it loads). */
  get duration(): number;
  /** Song time heard now, seconds; setting it seeks. */
  get currentTime(): number;
  set currentTime(timeSeconds: number);
  /** Whether the dancer is dancing to the microphone (the listen attribute's Listen button). */
  get listening(): boolean;
  /** Whether the whole dance has been generated (playback can start before). */
  get complete(): boolean;
  /**
   * The dancer as shown now: the song time of the frame last drawn and each joint's world
   * position, a fresh copy per read. Null until a dance is drawn. For pages that attach
   * effects or labels to the dancer's hands or feet.
   */
  get pose(): DrawnPose | null;
  play(): Promise<void>;
  pause(): void;
  connectedCallback(): void;
  disconnectedCallback(): void;
  attributeChangedCallback(): void;
  addEventListener<K extends keyof DanceAnywayEventMap>(
    type: K,
    listener: (this: DanceAnywayElement, event: DanceAnywayEventMap[K]) => unknown,
    options?: boolean | AddEventListenerOptions,
  ): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
  removeEventListener<K extends keyof DanceAnywayEventMap>(
    type: K,
    listener: (this: DanceAnywayElement, event: DanceAnywayEventMap[K]) => unknown,
    options?: boolean | EventListenerOptions,
  ): void;
  removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void;
}

/**
 * Registers the element as `name` (default 'dance-anyway', which importing the package
 * already does); a name already defined is left as it is.
 */
export declare function defineDanceAnyway(name?: string): void;

declare global {
  interface HTMLElementTagNameMap {
    'dance-anyway': DanceAnywayElement;
  }
}
