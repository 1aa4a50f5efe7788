// Live mode on the page: the Listen control, the microphone, the analysis worker's live
// analysis, the window planner and the generation worker's live dance, the dancer drawn
// on the live clock, and a small readout (tempo, a dot that flashes on each beat).
//
//   microphone ─ AudioWorklet ─ analysis worker (features, tempo, beats) ─ page
//     ─ LivePlanner ─ generation worker (one window at a time) ─ live DanceMotion ─ view
//
// Stop listening (or leaving the page, or loading a song) ends the microphone track.
//
// What it measures is on the readout's data attributes (live clock seconds, ms): the
// analysis' lag and compute time, the window times and lead, when the dance for the
// music was asked for, arrived and went on screen; the live dance itself is handed out
// once, in a `livemotion` event on the readout (bench/live.bench.ts reads both).
import type { LiveBeatState } from '../audio/live-beats.ts';
import type { LiveAnalysisBatch, LiveAnalysisHandle } from '../audio/client.ts';
import { openMicrophone, microphoneError, type MicrophoneCapture } from '../audio/live-capture.ts';
import type { LiveDance } from '../generation/client.ts';
import type { DanceMotion, SkeletonDefinition } from '../motion/types.ts';
import { LivePlanner, LIVE_FPS } from './live-planner.ts';
import type { DanceStage } from './services.ts';

/** The longest listen: the live dance's buffer covers this much (as a song's 30-minute limit). */
export const MAX_LISTEN_SECONDS = 30 * 60;
const MIN_LEAD_SECONDS = 0.5;

export interface LiveModeServices {
  readonly stage: DanceStage;
  /** `samples`: the port the microphone's blocks arrive on (the worker takes it over). */
  openAnalysis(sampleRateHz: number, onBatch: (batch: LiveAnalysisBatch) => void, onError: (userMessage: string) => void, samples: MessagePort): LiveAnalysisHandle;
  openDance(seed: number): Promise<{ dance: LiveDance; skeleton: SkeletonDefinition; fps: number; windowFrames: number; seedFrames: number }>;
  /** Called before listening starts (the page drops its song). */
  beforeStart(): void;
  /** Called after listening stopped (the page shows its start screen again). */
  afterStop(): void;
  showError(message: string): void;
  announce(message: string): void;
}

interface Listening {
  readonly capture: MicrophoneCapture;
  readonly analysis: LiveAnalysisHandle;
  readonly dance: LiveDance;
  readonly planner: LivePlanner;
  readonly motion: DanceMotion;
  readonly beats: number[];
  state: LiveBeatState | null;
  inFlight: boolean;
  /** Recent window generation times, ms (the lead adapts to them). */
  readonly windowMs: number[];
  /** Live time when the first window made for music went on screen (NaN before). */
  dancingSince: number;
  firstMusicFrame: number;
  stageHasMotion: boolean;
  /** Analysis worker compute time, ms, and the audio it covered, s (its CPU share). */
  analysisComputeMs: number;
  /** Windows that reached the page after their first new frame's time (those frames never shown). */
  lateWindows: number;
}

export class ListenService {
  private readonly button: HTMLButtonElement;
  private readonly panel: HTMLElement;
  private readonly readout: HTMLElement;
  private readonly dot: HTMLElement;
  private listening: Listening | null = null;
  private starting = false;
  private frameRequest = 0;
  private seed = 1;

  constructor(private readonly services: LiveModeServices, elements: { button: HTMLButtonElement; panel: HTMLElement; readout: HTMLElement; dot: HTMLElement; stop: HTMLButtonElement }) {
    this.button = elements.button;
    this.panel = elements.panel;
    this.readout = elements.readout;
    this.dot = elements.dot;
    this.button.addEventListener('click', () => void this.start());
    elements.stop.addEventListener('click', () => void this.stop());
  }

  get active(): boolean {
    return this.listening !== null || this.starting;
  }

  async start(seed = this.seed): Promise<void> {
    if (this.active) return;
    this.starting = true;
    this.seed = seed;
    this.button.disabled = true;
    this.readout.dataset.mode = 'starting';
    let capture: MicrophoneCapture | null = null;
    try {
      const opened = await this.services.openDance(seed);
      // The microphone's blocks go from the AudioWorklet to the analysis worker directly.
      const channel = new MessageChannel();
      capture = await openMicrophone(channel.port1, () => {
        this.services.showError('The microphone stopped (it was unplugged or switched off). Press Listen to start again.');
        void this.stop();
      });
      // Only once the microphone is open: a refusal leaves the page as it was.
      this.services.beforeStart();
      const frames = MAX_LISTEN_SECONDS * LIVE_FPS;
      const motion: DanceMotion = {
        skeleton: opened.skeleton,
        fps: opened.fps,
        positions: new Float32Array(frames * opened.skeleton.parents.length * 3),
        frameCount: 0,
        complete: false,
        beatTimesSeconds: new Float32Array(0),
        durationSeconds: MAX_LISTEN_SECONDS,
      };
      const planner = new LivePlanner({ windowFrames: opened.windowFrames, seedFrames: opened.seedFrames });
      const analysis = this.services.openAnalysis(capture.sampleRateHz, (batch) => this.onBatch(batch), (message) => {
        this.services.showError(message);
        void this.stop();
      }, channel.port2);
      this.listening = {
        capture, analysis, dance: opened.dance, planner, motion, beats: [], state: null, inFlight: false, windowMs: [],
        dancingSince: Number.NaN, firstMusicFrame: -1, stageHasMotion: false, analysisComputeMs: 0, lateWindows: 0,
      };
      this.panel.hidden = false;
      this.button.setAttribute('aria-pressed', 'true');
      this.readout.dataset.mode = 'idle';
      this.readout.textContent = 'Listening… play some music.';
      this.services.announce('Listening through the microphone. Nothing is recorded or sent.');
      this.frameRequest = requestAnimationFrame(this.frame);
    } catch (error) {
      await capture?.stop();
      this.readout.dataset.mode = 'off';
      this.services.showError(microphoneError(error).userMessage);
      this.button.disabled = false;
    } finally {
      this.starting = false;
    }
  }

  /** Ends the microphone track, the live analysis and the live dance. */
  async stop(): Promise<void> {
    const l = this.listening;
    if (!l) return;
    this.listening = null;
    cancelAnimationFrame(this.frameRequest);
    l.analysis.stop();
    l.dance.close();
    // Before the wait: the page may be taking its stage down (a widget leaving the page).
    this.services.stage.setMotion(null);
    await l.capture.stop();
    this.panel.hidden = true;
    this.button.disabled = false;
    this.button.setAttribute('aria-pressed', 'false');
    this.readout.dataset.mode = 'off';
    this.services.afterStop();
    this.services.announce('Stopped listening; the microphone is off.');
  }

  private onBatch(batch: LiveAnalysisBatch): void {
    const l = this.listening;
    if (!l) return;
    l.planner.addRows(batch.firstMotionFrame, batch.motion);
    l.analysisComputeMs += batch.computeMs;
    this.readout.dataset.analysisComputeMs = l.analysisComputeMs.toFixed(1);
    this.readout.dataset.analysedSeconds = batch.analysedSeconds.toFixed(3);
    if (batch.beats) {
      // How far the analysis runs behind the microphone (it should keep up: well under a second).
      this.readout.dataset.analysisLagSeconds = (l.capture.nowSeconds() - batch.beats.nowSeconds).toFixed(2);
      l.state = batch.beats;
      l.planner.setBeats(batch.beats);
      const last = l.beats.length ? l.beats[l.beats.length - 1] : -Infinity;
      for (const t of batch.beats.recentBeatsSeconds) if (t > last + 1e-6) l.beats.push(t);
      this.showState(l, batch.beats);
    }
    this.requestWindow(l);
  }

  private requestWindow(l: Listening): void {
    if (l.inFlight) return;
    const sorted = [...l.windowMs].sort((a, b) => a - b);
    const typicalMs = sorted.length ? sorted[sorted.length >> 1] : 800;
    const lead = Math.max(MIN_LEAD_SECONDS, (1.5 * typicalMs) / 1000 + 0.2);
    this.readout.dataset.windowMs = typicalMs.toFixed(0);
    this.readout.dataset.leadSeconds = lead.toFixed(2);
    const now = l.capture.nowSeconds();
    const plan = l.planner.plan(now, lead);
    if (!plan) return;
    l.inFlight = true;
    const t0 = performance.now();
    const firstDance = plan.mode === 'dance' && l.firstMusicFrame < 0;
    if (firstDance) {
      this.readout.dataset.danceAskedSeconds = now.toFixed(3);
      this.readout.dataset.danceLeadSeconds = lead.toFixed(3);
      this.readout.dataset.danceFirstFrame = String(plan.firstNewFrame);
      this.readout.dataset.windowTimesMs = l.windowMs.map((ms) => ms.toFixed(0)).join(' ');
    }
    l.dance.window({ firstNewFrame: plan.firstNewFrame, audio: plan.audio, beats: plan.beats }).then(
      (result) => {
        if (this.listening !== l) return;
        l.inFlight = false;
        l.windowMs.push(performance.now() - t0);
        if (l.windowMs.length > 9) l.windowMs.shift();
        if (result.startFrame < l.capture.nowSeconds() * LIVE_FPS) this.readout.dataset.lateWindows = String(++l.lateWindows);
        this.place(l, result.startFrame, result.frameCount, result.positions);
        if (firstDance) this.readout.dataset.danceReadySeconds = l.capture.nowSeconds().toFixed(3);
        if (plan.mode === 'dance' && l.firstMusicFrame < 0) l.firstMusicFrame = result.startFrame;
        if (plan.mode === 'idle') l.firstMusicFrame = -1;
        this.requestWindow(l);
      },
      (error: unknown) => {
        if (this.listening !== l || (error instanceof DOMException && error.name === 'AbortError')) return;
        this.services.showError(`Live mode stopped: the dance engine failed (${error instanceof Error ? error.message : String(error)}). Press Listen to start again.`);
        void this.stop();
      },
    );
  }

  /** Writes a window's frames into the live dance; a gap before them holds the last pose. */
  private place(l: Listening, startFrame: number, frameCount: number, positions: Float32Array): void {
    const m = l.motion;
    const J3 = m.skeleton.parents.length * 3;
    const end = Math.min(startFrame + frameCount, m.positions.length / J3);
    if (startFrame >= end) {
      this.services.showError(`Live mode listens for up to ${MAX_LISTEN_SECONDS / 60} minutes at a time. Press Listen to go on.`);
      void this.stop();
      return;
    }
    const holdFrom = m.frameCount === 0 ? 0 : Math.min(m.frameCount, startFrame);
    const hold = m.frameCount === 0 ? positions.subarray(0, J3) : m.positions.slice((holdFrom - 1) * J3, holdFrom * J3);
    for (let f = holdFrom; f < startFrame; f++) m.positions.set(hold, f * J3);
    m.positions.set(positions.subarray(0, (end - startFrame) * J3), startFrame * J3);
    m.frameCount = end;
    if (!l.stageHasMotion) {
      l.stageHasMotion = true;
      this.services.stage.setMotion(m);
      this.readout.dispatchEvent(new CustomEvent<DanceMotion>('livemotion', { detail: m }));
    }
  }

  private showState(l: Listening, state: LiveBeatState): void {
    this.readout.dataset.mode = state.mode;
    this.readout.dataset.tempoBpm = state.tempoBpm.toFixed(1);
    this.readout.dataset.beatTimes = l.beats.slice(-512).map((t) => t.toFixed(3)).join(' ');
    this.readout.textContent = state.mode === 'dancing'
      ? `Live: ${Math.round(state.tempoBpm)} BPM`
      : state.mode === 'listening' ? 'Live: finding the beat…' : 'Live: waiting for music…';
  }

  private readonly frame = (): void => {
    const l = this.listening;
    if (!l) return;
    this.frameRequest = requestAnimationFrame(this.frame);
    const now = l.capture.nowSeconds();
    if (l.stageHasMotion) this.services.stage.renderAt(now);
    if (l.firstMusicFrame >= 0 && Number.isNaN(l.dancingSince) && now * LIVE_FPS >= l.firstMusicFrame) {
      l.dancingSince = now;
      this.readout.dataset.dancingSince = now.toFixed(3);
      this.readout.dataset.musicSince = String(l.state?.musicStartSeconds ?? '');
    }
    if (l.firstMusicFrame < 0 && !Number.isNaN(l.dancingSince)) {
      l.dancingSince = Number.NaN;
      delete this.readout.dataset.dancingSince;
    }
    // The beat dot: lit for 100 ms from each beat (committed or predicted).
    const beats = l.state?.mode === 'dancing' ? [...(l.state.recentBeatsSeconds ?? []), ...l.state.nextBeatsSeconds] : [];
    const lit = beats.some((b) => now >= b && now < b + 0.1);
    if (this.dot.classList.contains('on') !== lit) this.dot.classList.toggle('on', lit);
    this.readout.dataset.liveSeconds = now.toFixed(4);
  };

  dispose(): void {
    void this.stop();
  }
}
