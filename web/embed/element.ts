// <dance-anyway src="song.mp3">: a dancer for any page. Attributes: src, character
// (default | stick | URL of a .glb/.gltf/.vrm), seed, autoplay, controls, listen (a
// Listen button: live mode, widget-listen.ts), models (the folder the networks are served
// from). Properties: currentTime, duration, paused, readyState, complete, listening,
// pose (the joints' world positions in the frame shown). Events:
// progress {stage, fraction}, ready {durationSeconds, tempoBpm, seed, backend}, error
// {message}, ended. Sized by CSS: the canvas fills the host's box and follows it
// (ResizeObserver in the view). Every widget on a page shares one model runtime (runtime.ts).
import { SongPlayer } from '../playback/song-player.ts';
import { describeError, isAbortError } from '../ui/alert.ts';
import type { DrawnPose } from '../render/dance-view.ts';
import { DanceViewStage } from '../ui/stage-service.ts';
import { LISTEN_TEXT, loadSong, NO_SONG_TEXT, STAGE_TEXT, startDance, type LoadedSong, type StartedDance, type WidgetStage } from './dance-loader.ts';
import { parseWidgetOptions, WIDGET_ATTRIBUTES, type WidgetAttribute, type WidgetOptions } from './options.ts';
import { leaseRuntime, type RuntimeLease } from './runtime.ts';
import { ShadowView } from './shadow-view.ts';
import { defaultModels } from './default-models.ts';
import { WidgetListen } from './widget-listen.ts';
import { WidgetCharacter } from './widget-character.ts';
import type { DanceAnywayEventMap, DanceErrorDetail, DanceProgressDetail, DanceReadyDetail, DanceReadyState } from './events.ts';

/** Frames drawn after a change while paused: the follow camera eases in over about a second. */
const SETTLE_FRAMES = 60;

export class DanceAnywayElement extends HTMLElement {
  static readonly observedAttributes: readonly WidgetAttribute[] = WIDGET_ATTRIBUTES;

  private readonly view: ShadowView;
  private options: WidgetOptions | null = null;
  private lease: RuntimeLease | null = null;
  private stage: DanceViewStage | null = null;
  private song: LoadedSong | null = null;
  private dance: StartedDance | null = null;
  private player: SongPlayer | null = null;
  private readonly live: WidgetListen;
  /** The song loaded or loading now (null: none, or its load failed). */
  private songSrc: string | null = null;
  private songWork: AbortController | null = null;
  private danceWork: AbortController | null = null;
  private readonly character: WidgetCharacter;
  private updateQueued = false;
  private frameRequest = 0;
  private settleFrames = 0;
  private wasPlaying = false;
  private onScreen = true;
  private intersection: IntersectionObserver | null = null;
  private state: DanceReadyState = 'idle';

  constructor() {
    super();
    this.view = new ShadowView(this.attachShadow({ mode: 'open' }), {
      togglePlay: () => void (this.paused ? this.play() : this.pause()),
      seek: (t) => {
        this.currentTime = t;
      },
    });
    this.character = new WidgetCharacter(
      () => this.invalidate(),
      (message, cause) => this.fail(`${message} The default dancer is shown instead.`, cause, false),
    );
    this.live = new WidgetListen(this.view, {
      stage: () => this.stage,
      lease: () => this.lease,
      beforeStart: () => {
        this.pause();
        this.view.hideStatus();
        this.view.setPlayable(this.player !== null);
      },
      afterStop: () => this.afterListening(),
      fail: (message) => this.fail(message, undefined, false),
    });
  }

  /** Where loading stands: 'ready' once a dance can play (it may still be growing). */
  get readyState(): DanceReadyState {
    return this.state;
  }
  get paused(): boolean {
    return !this.player?.playing;
  }
  get duration(): number {
    return this.song?.buffer.duration ?? 0;
  }
  /** Song time heard now, seconds; setting it seeks. */
  get currentTime(): number {
    return this.player?.clock.timeSeconds ?? 0;
  }
  set currentTime(timeSeconds: number) {
    if (!this.player || !Number.isFinite(timeSeconds)) return;
    this.player.seek(Math.min(this.duration, Math.max(0, timeSeconds)));
    this.invalidate();
  }
  /** Whether the dancer is dancing to the microphone (live mode, the listen attribute). */
  get listening(): boolean {
    return this.live.active;
  }
  /** Whether the whole dance has been generated (playback can start before). */
  get complete(): boolean {
    return this.dance?.motion.complete ?? false;
  }

  /**
   * The dancer as shown now: the song time of the frame last drawn and each joint's world
   * position (metres, Y up; names in `jointNames`), a fresh copy per read. Null until a
   * dance is drawn. For pages that attach effects or labels to the dancer's hands or feet.
   */
  get pose(): DrawnPose | null {
    return this.stage?.drawnPose() ?? null;
  }

  async play(): Promise<void> {
    const player = this.player;
    if (!player || player.playing) return;
    if (this.live.active) await this.live.stop();
    try {
      await player.play();
    } catch (error) {
      this.fail(`The browser would not play the song (${describeError(error)}). Press Play again.`);
      return;
    }
    this.view.setPlaying(true);
  }

  pause(): void {
    this.player?.pause();
    this.view.setPlaying(false);
    this.invalidate();
  }

  connectedCallback(): void {
    if (!this.stage) {
      this.stage = new DanceViewStage();
      this.stage.setChangeListener(() => this.invalidate());
      this.view.setCanvas(this.stage.canvas);
      this.character.reset();
    }
    if (typeof IntersectionObserver !== 'undefined' && !this.intersection) {
      this.intersection = new IntersectionObserver((entries) => {
        this.onScreen = entries[entries.length - 1]?.isIntersecting ?? true;
        this.invalidate();
      });
      this.intersection.observe(this);
    }
    if (!this.frameRequest) this.frameRequest = requestAnimationFrame(this.frame);
    this.queueUpdate();
  }

  disconnectedCallback(): void {
    // A move within the page disconnects and reconnects in one task: keep everything then.
    setTimeout(() => {
      if (!this.isConnected) this.teardown();
    }, 0);
  }

  attributeChangedCallback(): void {
    if (this.isConnected) this.queueUpdate();
  }

  /** Attributes set together (as a parser or a script does) cause one update. */
  private queueUpdate(): void {
    if (this.updateQueued) return;
    this.updateQueued = true;
    queueMicrotask(() => {
      this.updateQueued = false;
      if (this.isConnected) this.update();
    });
  }

  private update(): void {
    let options: WidgetOptions;
    try {
      options = parseWidgetOptions((name) => this.getAttribute(name), document.baseURI, defaultModels().url);
    } catch (error) {
      this.fail(describeError(error));
      return;
    }
    const previous = this.options;
    this.options = options;
    this.view.showControls(options.controls);
    // A runtime whose models failed to load is dropped: setting src again retries it.
    if (!this.lease || previous?.modelsUrl !== options.modelsUrl || (this.lease.stale() && this.state === 'error')) {
      this.lease?.release();
      const defaults = defaultModels();
      this.lease = leaseRuntime(options.modelsUrl, options.modelsUrl === defaults.url ? defaults.files : undefined);
      this.songSrc = null;
    }
    if (this.stage) this.character.apply(this.stage, options.character);
    this.live.apply(options.listen);
    if (options.src === null) {
      this.stopSong();
      this.songSrc = null;
      this.state = 'idle';
      if (!this.live.active) this.view.showProgress(options.listen ? LISTEN_TEXT : NO_SONG_TEXT, 0);
      return;
    }
    if (this.songSrc !== options.src) this.loadSongAndDance(options.src);
    // While the song still loads, its dance will use the seed current then.
    else if (this.song && (this.dance?.seed !== options.seed || this.dance?.edits !== options.edits)) this.generate(this.song, options.seed);
  }

  private loadSongAndDance(src: string): void {
    const lease = this.lease;
    if (!lease) return;
    void this.live.stop();
    this.stopSong();
    const work = new AbortController();
    this.songWork = work;
    this.songSrc = src;
    this.state = 'loading';
    loadSong(lease, src, work.signal, this.progress(work.signal)).then(
      (song) => {
        if (work.signal.aborted) return;
        this.songWork = null;
        this.song = song;
        this.generate(song, this.options?.seed ?? 0);
      },
      (error: unknown) => {
        if (work.signal.aborted) return;
        // Setting src again (even to the same URL) retries.
        this.songSrc = null;
        this.songWork = null;
        this.fail(describeError(error), error);
      },
    );
  }

  private generate(song: LoadedSong, seed: number): void {
    const lease = this.lease;
    if (!lease || !this.stage) return;
    this.danceWork?.abort();
    const work = new AbortController();
    this.danceWork = work;
    this.state = 'loading';
    const onProgress = this.progress(work.signal);
    startDance(lease, song, seed, this.options?.edits ?? null, work.signal, onProgress).then(
      async (dance) => {
        if (work.signal.aborted || !this.stage) return;
        this.dance = dance;
        this.showDance(lease, song, dance);
        const backend = await lease.prepared;
        this.state = 'ready';
        this.emit<DanceReadyDetail>('ready', { durationSeconds: song.buffer.duration, tempoBpm: song.analysis.tempoBpm, seed, backend: backend.backend });
        if (this.options?.autoplay && !this.live.active) this.autoplay();
        await dance.finished;
        if (!work.signal.aborted) onProgress('generating', 1);
      },
    ).catch((error: unknown) => {
      if (work.signal.aborted || isAbortError(error)) return;
      // The part already generated stays playable; the message says what happened.
      this.fail(describeError(error), error);
    });
  }

  private showDance(lease: RuntimeLease, song: LoadedSong, dance: StartedDance): void {
    const stage = this.stage;
    if (!stage) return;
    // While listening the stage shows the live dance; this one comes back when it stops.
    if (!this.live.active) stage.setMotion(dance.motion);
    if (!this.player || this.song !== song) {
      this.player?.dispose();
      this.player = new SongPlayer(lease.audioContext(), song.buffer);
    }
    this.view.setDuration(song.buffer.duration);
    this.view.setPlayable(true, !this.live.active && !this.options?.autoplay && !this.options?.controls);
    this.view.setPlaying(this.player.playing);
    this.view.hideStatus();
    this.invalidate();
  }

  /**
   * Autoplay as <video autoplay>: where the browser blocks audio until the visitor
   * interacts, the Play button is offered and playback starts once audio may run.
   */
  private autoplay(): void {
    const context = this.lease?.audioContext();
    const player = this.player;
    if (!context || !player) return;
    if (context.state === 'running') {
      void this.play();
      return;
    }
    this.view.setPlayable(true, true);
    context.resume().then(
      () => {
        if (this.player === player && !player.clock.ended) void this.play();
      },
      () => undefined,
    );
  }

  /** The song's dance (if any) comes back on the stage, paused where it was. */
  private afterListening(): void {
    if (this.dance && this.stage) {
      this.stage.setMotion(this.dance.motion);
      this.view.setPlayable(true, !this.options?.autoplay && !this.options?.controls);
    } else if (this.options && this.options.src === null) {
      this.view.showProgress(this.options.listen ? LISTEN_TEXT : NO_SONG_TEXT, 0);
    }
    this.invalidate();
  }

  private progress(signal: AbortSignal): (stage: WidgetStage, fraction: number) => void {
    return (stage, fraction) => {
      if (signal.aborted) return;
      if (this.state === 'loading') this.view.showProgress(STAGE_TEXT[stage], fraction);
      this.emit<DanceProgressDetail>('progress', { stage, fraction });
    };
  }

  private fail(message: string, cause?: unknown, fatal = true): void {
    if (cause !== undefined) console.warn('<dance-anyway>:', cause);
    if (fatal && !this.dance) this.state = 'error';
    this.view.showError(message);
    this.emit<DanceErrorDetail>('error', { message });
  }

  private emit<T>(type: string, detail: T): void {
    this.dispatchEvent(new CustomEvent<T>(type, { detail }));
  }

  private invalidate(): void {
    this.settleFrames = SETTLE_FRAMES;
  }

  private readonly frame = (): void => {
    this.frameRequest = requestAnimationFrame(this.frame);
    const player = this.player;
    const playing = player?.playing ?? false;
    if (this.wasPlaying && !playing && player?.clock.ended) {
      this.view.setPlaying(false);
      this.emit('ended', null);
      this.invalidate();
    }
    this.wasPlaying = playing;
    // While listening, the live dance is drawn on the live clock (listen-service.ts).
    if (this.live.active) return;
    if (!this.stage || !this.onScreen || (!playing && this.settleFrames <= 0)) return;
    if (!playing) this.settleFrames--;
    const t = player?.clock.timeSeconds ?? 0;
    this.stage.renderAt(t);
    this.view.showTime(t, this.duration);
  };

  private stopSong(): void {
    this.songWork?.abort();
    this.danceWork?.abort();
    this.songWork = null;
    this.danceWork = null;
    this.song = null;
    this.dance = null;
    this.player?.dispose();
    this.player = null;
    this.wasPlaying = false;
    if (!this.live.active) this.stage?.setMotion(null); // the live dance stays on
    this.view.setPlayable(false);
    this.view.setPlaying(false);
  }

  private teardown(): void {
    void this.live.stop();
    this.stopSong();
    this.songSrc = null;
    this.character.cancel();
    cancelAnimationFrame(this.frameRequest);
    this.frameRequest = 0;
    this.intersection?.disconnect();
    this.intersection = null;
    this.stage?.dispose();
    this.stage = null;
    this.lease?.release();
    this.lease = null;
    this.options = null;
    this.state = 'idle';
  }
}

/** Registers the element once, even if the script is loaded twice. */
export function defineDanceAnyway(name = 'dance-anyway'): void {
  if (!customElements.get(name)) customElements.define(name, DanceAnywayElement);
}

// Merged into the class: typed listeners for the widget's own events.
export interface DanceAnywayElement {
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
