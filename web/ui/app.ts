// The app page's controller: a song goes decode → analyse → generate, each stage with
// progress and cancellable; playback follows the audio clock; the seed lives in the URL.
// It composes the services (services.ts), the song pipeline (song-pipeline.ts: bytes →
// decoded → analysed) and the page's static elements (index.html, song-panel.ts).
import type { DanceMotion } from '../motion/types.ts';
import { AlertRegion, describeError, isAbortError } from './alert.ts';
import { wireAppControls } from './app-controls.ts';
import { BeatEditor } from './beat-editor.ts';
import { byId } from './elements.ts';
import { ExportPanel, type MotionWriters } from './export-panel.ts';
import { formatClock } from './format.ts';
import { ProgressCard } from './progress-card.ts';
import { SongPanel } from './song-panel.ts';
import { decodeAndAnalyse, type SongSource } from './song-pipeline.ts';
import type { DanceGenerationService, DanceStage, SongAnalysis, SongAnalyzer } from './services.ts';
import { prepareDancerOnceReady, startEngine, startHelpersWhenIdle } from './engine-status.ts';
import { ViewPanel } from './view-panel.ts';
import { Timeline } from './timeline.ts';
import { Transport } from './transport.ts';
import { randomSeed, readShareState, writeShareState } from './url-state.ts';
import { markJourney } from '../util/journey-marks.ts';

export interface AppServices {
  readonly analyzer: SongAnalyzer;
  readonly generator: DanceGenerationService;
  readonly stage: DanceStage;
  readonly writers: MotionWriters;
  /** URL of the bundled demo song, on our own origin. */
  readonly demoSongUrl: string;
  readonly demoSongName: string;
  /** Live mode (listen-service.ts): while active it draws the dancer on its own clock. */
  readonly live?: { readonly active: boolean; stop(): Promise<void>; dispose(): void };
}

/** The song being worked on; replaced (and its work aborted) when another arrives. */
interface SongState {
  readonly name: string;
  readonly isDemo: boolean;
  readonly controller: AbortController;
  buffer: AudioBuffer | null;
  analysis: SongAnalysis | null;
  motion: DanceMotion | null;
  /** Aborts the current generation only (a new dance keeps the song). */
  dance: AbortController | null;
}

export class App {
  private readonly alert = new AlertRegion(byId('alert', HTMLDivElement));
  private readonly progress = new ProgressCard(
    byId('progress-card', HTMLDivElement),
    byId('progress-song', HTMLParagraphElement),
    byId('generating-pill', HTMLDivElement),
    byId('progress-live', HTMLParagraphElement),
  );
  private readonly songPanel = new SongPanel();
  private readonly timeline: Timeline;
  private readonly exports: ExportPanel;
  private readonly view: ViewPanel;
  private readonly editor: BeatEditor;
  private readonly playButton = byId('play-button', HTMLButtonElement);
  private readonly clockLabel = byId('clock', HTMLSpanElement);
  private readonly newDanceButton = byId('new-dance', HTMLButtonElement);
  private readonly copyLinkButton = byId('copy-link', HTMLButtonElement);
  private readonly seedOutput = byId('seed-value', HTMLOutputElement);
  private readonly emptyState = byId('empty-state', HTMLDivElement);
  private song: SongState | null = null;
  private readonly transport = new Transport(this.playButton, {
    buffer: () => this.song?.buffer ?? null,
    invalidate: () => { this.needsRender = true; },
    showError: (message) => this.alert.show(message),
  });
  private seed: number;
  private needsRender = true;
  /**
   * Set from a dance's first window until the frame that paints its Play button: a 3D
   * redraw asked for meanwhile (the new motion moves the camera) waits, as it would hold
   * the button back by its render (0.9 s for a first song's first frame on a software GPU).
   */
  private holdRender = false;
  /** The next 3D frame is a new dance's first: marked (journey) once it is drawn. */
  private markDanceFrame = false;
  private recording = false;
  private frameRequest = 0;
  private lastClockText = '';
  private firstFrameMarked = false;
  private readonly cleanups: Array<() => void> = [];

  constructor(private readonly services: AppServices) {
    const share = readShareState(location.search);
    this.seed = share.seed ?? randomSeed();
    this.timeline = new Timeline((t) => this.seek(t));
    byId('timeline-slot', HTMLDivElement).append(this.timeline.element);
    this.editor = new BeatEditor({
      stage: services.stage,
      timeline: this.timeline,
      pause: () => this.pause(),
      seek: (t) => this.seek(t),
      timeSeconds: () => this.timeSeconds,
      motionChanged: () => { this.services.stage.setMotion(this.song?.motion ?? null); this.needsRender = true; },
      editsChanged: () => this.updateUrl(),
      showError: (message) => this.alert.show(message),
    });
    this.editor.setPendingFromUrl(share.edits);
    byId('viewport', HTMLDivElement).append(services.stage.canvas);
    markJourney('app:stage-created');
    this.exports = new ExportPanel({
      stage: services.stage,
      writers: services.writers,
      current: () => this.exportContext(),
      pause: () => this.pause(),
      setRecording: (on) => { this.recording = on; this.needsRender = true; },
      onError: (message) => this.alert.show(message),
    });
    this.view = new ViewPanel(services.stage, {
      invalidate: () => { this.needsRender = true; },
      announce: (text) => this.exports.announce(text),
      clearAlert: () => this.alert.clear(),
      showError: (message) => this.alert.show(message),
    });
    this.wireControls();
    this.showSeed();
    // The seed goes into the address now, not mid-song: a changed URL makes the browser
    // fetch the page icon again, and processing a song must make no request at all.
    if (!share.demoSong) this.updateUrl();
    const engineReady = startEngine(this.services.analyzer, this.services.generator, this.alert);
    prepareDancerOnceReady(this.services.generator, this.services.stage, () => Boolean(this.song?.motion));
    startHelpersWhenIdle(engineReady, this.services.generator, () => Boolean(this.song));
    this.frameRequest = requestAnimationFrame(this.frame);
    if (share.demoSong) void this.loadSong({ kind: 'demo' });
  }

  /** Starts a song from a file or the demo; any song in progress is cancelled first. */
  async loadSong(source: SongSource): Promise<void> {
    void this.services.live?.stop();
    markJourney('song:given');
    this.cancel(false);
    this.alert.clear();
    const name = source.kind === 'demo' ? this.services.demoSongName : source.file.name;
    const song: SongState = { name, isDemo: source.kind === 'demo', controller: new AbortController(), buffer: null, analysis: null, motion: null, dance: null };
    this.song = song;
    const signal = song.controller.signal;
    this.resetView(name);
    this.updateUrl();
    try {
      let peaks: Float32Array = new Float32Array(0);
      const { buffer, analysis } = await decodeAndAnalyse(source, name, this.services.analyzer, this.services.demoSongUrl, signal, {
        progress: (stage, fraction) => this.progress.update(stage, fraction),
        decoded: (decoded, wave) => {
          song.buffer = decoded;
          peaks = wave;
          this.timeline.setData({ durationSeconds: decoded.duration, peaks, beatTimesSeconds: new Float32Array(0) });
          this.songPanel.facts(decoded.duration, null);
        },
      });
      song.analysis = analysis;
      this.timeline.setData({ durationSeconds: buffer.duration, peaks, beatTimesSeconds: analysis.beatTimesSeconds });
      this.songPanel.facts(analysis.durationSeconds, analysis);
      if (analysis.warnings.length > 0) this.exports.announce(analysis.warnings.join(' '));
      await this.generate(song);
    } catch (error) {
      this.handleFailure(song, error);
    }
  }

  /** Regenerates the current song's dance with a new seed (the URL follows). */
  async newDance(seed: number = randomSeed()): Promise<void> {
    const song = this.song;
    if (!song?.analysis) return;
    // Locked edits go on into the new dance as the poses they hold (read before the abort frees them).
    this.editor.setPending(await this.editor.lockedForNewDance());
    song.dance?.abort();
    this.seed = seed;
    this.showSeed();
    this.updateUrl();
    this.progress.start(song.name, 'generating');
    try {
      await this.generate(song);
    } catch (error) {
      this.handleFailure(song, error);
    }
  }

  /** Stops whatever is in progress; with `announce`, says so and returns to the start screen. */
  cancel(announce = true): void {
    const song = this.song;
    if (!song) return;
    const working = this.progress.visible || (song.motion !== null && !song.motion.complete);
    if (announce && !working) return;
    song.controller.abort();
    song.dance?.abort();
    this.song = null;
    this.editor.detach();
    this.transport.reset();
    this.services.stage.setMotion(null);
    this.timeline.setData(null);
    this.progress.hide();
    this.exports.setAvailable(false);
    this.setPlayable(false);
    this.songPanel.clear();
    this.emptyState.hidden = false;
    this.needsRender = true;
    if (announce) this.exports.announce('Cancelled. Drop a song or play the demo to start again.');
  }

  async togglePlay(): Promise<void> {
    if (!this.song?.motion || !this.song.buffer) return;
    await this.transport.toggle();
  }

  pause(): void {
    this.transport.pause();
  }

  seek(timeSeconds: number): void {
    this.transport.seek(timeSeconds);
  }

  get timeSeconds(): number {
    return this.transport.timeSeconds;
  }

  /** Shows a plain message in the page's alert region (live mode's errors). */
  showError(message: string): void {
    this.alert.show(message);
  }

  announce(message: string): void {
    this.exports.announce(message);
  }

  dispose(): void {
    this.services.live?.dispose();
    this.cancel(false);
    cancelAnimationFrame(this.frameRequest);
    this.editor.dispose();
    for (const cleanup of this.cleanups) cleanup();
    this.timeline.dispose();
    this.transport.dispose();
    this.services.stage.dispose();
    this.services.generator.dispose();
    this.services.analyzer.dispose();
  }

  private async generate(song: SongState): Promise<void> {
    const analysis = song.analysis;
    if (!analysis) return;
    const dance = new AbortController();
    song.dance = dance;
    // Either a new song (song.controller) or a new dance (dance) stops this generation.
    const signal = AbortSignal.any([song.controller.signal, dance.signal]);
    this.exports.setAvailable(false);
    this.editor.detach();
    this.progress.update('generating', 0);
    const seed = this.seed;
    const { motion, finished, editing } = await this.services.generator.start(analysis, seed, signal, (p) => {
      if (signal.aborted) return;
      const fraction = p.windowCount > 0 ? p.windowsDone / p.windowCount : 0;
      this.progress.update('generating', fraction);
      if (!song.motion) return;
      this.progress.showPill(`Generating the rest of the dance… ${Math.round(fraction * 100)}%`);
      // A window changes the picture only if the shown pose reaches into its frames (a
      // paused view before them keeps its pose): no 3D redraw per window message otherwise.
      if (this.timeSeconds * song.motion.fps + 1 >= p.startFrame) this.needsRender = true;
    }, { edits: this.editor.takePending(), editable: true });
    signal.throwIfAborted();
    markJourney('song:first-window');
    song.motion = motion;
    this.holdRender = true;
    this.markDanceFrame = true;
    this.services.stage.setMotion(motion);
    this.emptyState.hidden = true;
    this.setPlayable(true);
    markJourney('song:playable');
    this.progress.showPill('Generating the rest of the dance…');
    // The enabled Play button paints in the next frame, the first 3D frame of the dance in
    // the one after: its render (seconds on a software GPU) would hold the button back.
    requestAnimationFrame(() => {
      this.holdRender = false;
      this.needsRender = true;
      setTimeout(() => markJourney('song:play-shown'), 0);
    });
    await finished;
    signal.throwIfAborted();
    // The view sized its floor and scale from the first window; now that the whole dance
    // is here it measures again, as the exports (built on the complete dance) do.
    this.services.stage.setMotion(motion);
    this.needsRender = true;
    markJourney('song:complete');
    // Helpers not started at engine ready because this song was in the works (engine-status.ts).
    this.services.generator.startHelpers?.();
    this.progress.hide();
    this.exports.setAvailable(true);
    this.editor.attach({ motion, editing, seed, songName: song.name });
    this.exports.announce(`Dance ready: seed ${seed}. Press Play, or export it below.`);
  }

  private handleFailure(song: SongState, error: unknown): void {
    if (isAbortError(error) || song.controller.signal.aborted || song.dance?.signal.aborted) return;
    console.warn('DanceAnyWay:', error);
    this.alert.show(describeError(error));
    if (song.motion?.frameCount) {
      // The part already generated stays playable.
      this.progress.hide();
      return;
    }
    this.cancel(false);
  }

  private resetView(name: string): void {
    this.transport.reset();
    this.services.stage.setMotion(null);
    this.timeline.setData(null);
    this.editor.detach();
    this.exports.setAvailable(false);
    this.exports.announce('');
    this.setPlayable(false);
    this.emptyState.hidden = true;
    this.progress.start(name);
    this.songPanel.start(name);
  }

  private setPlayable(playable: boolean): void {
    this.playButton.disabled = !playable;
    this.newDanceButton.disabled = !playable;
    this.copyLinkButton.disabled = !playable;
  }

  private showSeed(): void {
    this.seedOutput.textContent = String(this.seed);
  }

  private updateUrl(): void {
    const search = writeShareState(location.search, { seed: this.seed, demoSong: this.song?.isDemo ?? false, edits: this.editor.urlValue });
    history.replaceState(history.state, '', `${location.pathname}${search}${location.hash}`);
  }

  private exportContext(): { motion: DanceMotion; buffer: AudioBuffer; songName: string; seed: number; timeSeconds: number } | null {
    const song = this.song;
    if (!song?.motion?.complete || !song.buffer) return null;
    return { motion: song.motion, buffer: song.buffer, songName: song.name, seed: this.seed, timeSeconds: this.timeSeconds };
  }

  private readonly frame = (): void => {
    this.frameRequest = requestAnimationFrame(this.frame);
    if (this.recording || this.services.live?.active) return;
    const playing = this.transport.playing;
    const t = this.timeSeconds;
    const motion = this.song?.motion;
    if ((playing || this.needsRender) && !this.holdRender) {
      this.needsRender = false;
      this.services.stage.renderAt(t);
      if (this.markDanceFrame) {
        this.markDanceFrame = false;
        setTimeout(() => markJourney('song:first-dance-frame'), 0);
      }
      if (!this.firstFrameMarked) {
        this.firstFrameMarked = true;
        markJourney('app:first-frame');
      }
    }
    const generated = motion ? motion.frameCount / motion.fps : 0;
    this.timeline.update(t, generated);
    const duration = this.song?.buffer?.duration ?? 0;
    const text = `${formatClock(t)} / ${formatClock(duration)}`;
    if (text !== this.lastClockText) {
      this.lastClockText = text;
      this.clockLabel.textContent = text;
    }
    this.transport.followEnd();
  };

  private wireControls(): void {
    this.cleanups.push(...wireAppControls({
      loadFile: (file) => void this.loadSong({ kind: 'file', file }),
      loadDemo: () => void this.loadSong({ kind: 'demo' }),
      loadRig: (file) => void this.view.loadRig(file),
      cancel: () => this.cancel(),
      togglePlay: () => void this.togglePlay(),
      newDance: () => { if (!this.newDanceButton.disabled) void this.newDance(); },
      copyLink: () => void this.copyLink(),
      seekBy: (d) => this.seek(this.timeSeconds + d),
      seekTo: (where) => this.seek(where === 'start' ? 0 : (this.song?.buffer?.duration ?? 0)),
      toggleCamera: () => this.view.toggleCamera(),
    }));
    this.services.stage.setChangeListener(() => { this.needsRender = true; });
  }

  private async copyLink(): Promise<void> {
    const url = location.href;
    try {
      await navigator.clipboard.writeText(url);
      this.exports.announce(this.song?.isDemo ? 'Link copied.' : 'Link copied. Whoever opens it needs the same song file to see this dance.');
    } catch {
      this.exports.announce(`Copy this link: ${url}`);
    }
  }
}
