// The timeline: waveform, beat markers, how far the dance is generated, and the
// playhead, on one canvas. It is also the seek slider (role="slider") for keyboards
// and screen readers.
import { h } from './dom.ts';
import { formatClock, spokenDuration } from './format.ts';

/** Number of waveform bins kept; drawing scales them to the canvas width. */
const PEAK_BINS = 1200;
const KEY_STEP_SECONDS = 5;
const PAGE_STEP_SECONDS = 30;

export interface TimelineData {
  readonly durationSeconds: number;
  /** (PEAK_BINS × 2) min/max pairs from computePeaks. */
  readonly peaks: Float32Array;
  readonly beatTimesSeconds: Float32Array;
}

export const TIMELINE_PEAK_BINS = PEAK_BINS;
/** A press this close (CSS px) to an editable beat's mark picks the beat instead of seeking. */
const BEAT_PICK_PX = 5;

/** The beats the editor can change: their times, which are edited, which is selected. */
export interface BeatMarks {
  readonly timesSeconds: readonly number[];
  readonly edited: ReadonlySet<number>;
  readonly selected: number | null;
}

export class Timeline {
  readonly element: HTMLDivElement;
  private readonly canvas: HTMLCanvasElement;
  private readonly context: CanvasRenderingContext2D;
  /** Waveform + beats, redrawn only when the data or the size changes. */
  private readonly staticLayer: HTMLCanvasElement;
  private data: TimelineData | null = null;
  private timeSeconds = 0;
  private generatedSeconds = 0;
  private drawnKey = '';
  private readonly resizeObserver: ResizeObserver;
  private dragging = false;
  private marks: BeatMarks | null = null;
  /** Called when a press lands on an editable beat's mark (index into `marks`). */
  onPickBeat: ((index: number) => void) | null = null;

  constructor(private readonly onSeek: (timeSeconds: number) => void) {
    this.canvas = h('canvas', { class: 'timeline-canvas', 'aria-hidden': 'true' });
    this.element = h('div', {
      class: 'timeline',
      role: 'slider',
      tabindex: 0,
      'aria-label': 'Song position',
      'aria-valuemin': 0,
      'aria-valuemax': 0,
      'aria-valuenow': 0,
      'aria-valuetext': 'No song loaded',
      'aria-disabled': 'true',
    }, [this.canvas]);
    const context = this.canvas.getContext('2d');
    if (!context) throw new Error('This browser cannot draw on a 2D canvas.');
    this.context = context;
    this.staticLayer = document.createElement('canvas');
    this.resizeObserver = new ResizeObserver(() => this.redrawStatic());
    this.resizeObserver.observe(this.element);
    this.element.addEventListener('pointerdown', this.handlePointerDown);
    this.element.addEventListener('pointermove', this.handlePointerMove);
    this.element.addEventListener('pointerup', this.handlePointerUp);
    this.element.addEventListener('pointercancel', this.handlePointerUp);
    this.element.addEventListener('keydown', this.handleKeyDown);
  }

  setData(data: TimelineData | null): void {
    this.data = data;
    this.timeSeconds = 0;
    this.generatedSeconds = 0;
    const duration = data?.durationSeconds ?? 0;
    this.element.setAttribute('aria-valuemax', String(Math.round(duration)));
    this.element.setAttribute('aria-disabled', data ? 'false' : 'true');
    this.updateAria();
    this.redrawStatic();
  }

  /** Called every animation frame; redraws only when a visible pixel would change. */
  update(timeSeconds: number, generatedSeconds: number): void {
    this.timeSeconds = timeSeconds;
    this.generatedSeconds = generatedSeconds;
    const width = this.canvas.width;
    const duration = this.data?.durationSeconds ?? 0;
    const px = duration > 0 ? Math.round((timeSeconds / duration) * width) : 0;
    const genPx = duration > 0 ? Math.round((generatedSeconds / duration) * width) : 0;
    const key = `${px}|${genPx}|${width}`;
    if (key === this.drawnKey) return;
    this.drawnKey = key;
    this.updateAria();
    this.draw();
  }

  /** Shows the editor's beats (null: none): edited ones filled, the selected one ringed. */
  setBeatMarks(marks: BeatMarks | null): void {
    this.marks = marks;
    this.drawnKey = '';
    this.draw();
  }

  dispose(): void {
    this.resizeObserver.disconnect();
  }

  private updateAria(): void {
    const duration = this.data?.durationSeconds ?? 0;
    // Tenths of a second: fine enough to follow playback, coarse enough to update rarely.
    const now = Math.round(this.timeSeconds * 10) / 10;
    if (this.element.getAttribute('aria-valuenow') === String(now) && this.data) return;
    this.element.setAttribute('aria-valuenow', String(now));
    this.element.setAttribute(
      'aria-valuetext',
      this.data ? `${spokenDuration(this.timeSeconds)} of ${spokenDuration(duration)}` : 'No song loaded',
    );
    this.element.title = this.data ? `${formatClock(this.timeSeconds)} / ${formatClock(duration)}` : '';
  }

  private redrawStatic(): void {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(this.element.clientWidth * ratio));
    const height = Math.max(1, Math.round(this.element.clientHeight * ratio));
    this.canvas.width = width;
    this.canvas.height = height;
    this.staticLayer.width = width;
    this.staticLayer.height = height;
    const g = this.staticLayer.getContext('2d');
    if (!g) return;
    g.clearRect(0, 0, width, height);
    const data = this.data;
    if (data && data.durationSeconds > 0) {
      const mid = height / 2;
      const bins = data.peaks.length / 2;
      const barWidth = Math.max(1, Math.round(2 * ratio));
      const gap = Math.max(1, Math.round(ratio));
      g.fillStyle = '#8a93a6';
      for (let x = 0; x < width; x += barWidth + gap) {
        const from = Math.floor((x / width) * bins);
        const to = Math.max(from + 1, Math.floor(((x + barWidth) / width) * bins));
        let low = 0;
        let high = 0;
        for (let b = from; b < to && b < bins; b++) {
          low = Math.min(low, data.peaks[b * 2]);
          high = Math.max(high, data.peaks[b * 2 + 1]);
        }
        const top = mid - Math.max(high, 0.02) * mid * 0.86;
        const bottom = mid - Math.min(low, -0.02) * mid * 0.86;
        g.fillRect(x, top, barWidth, bottom - top);
      }
      g.fillStyle = '#ffd166';
      const tick = Math.max(2, Math.round(4 * ratio));
      for (const beat of data.beatTimesSeconds) {
        const x = Math.round((beat / data.durationSeconds) * width);
        g.fillRect(x, 0, Math.max(1, Math.round(ratio)), tick);
        g.fillRect(x, height - tick, Math.max(1, Math.round(ratio)), tick);
      }
    }
    this.drawnKey = '';
    this.draw();
  }

  private draw(): void {
    const g = this.context;
    const { width, height } = this.canvas;
    g.clearRect(0, 0, width, height);
    g.drawImage(this.staticLayer, 0, 0);
    const duration = this.data?.durationSeconds ?? 0;
    if (duration <= 0) return;
    const ratio = window.devicePixelRatio || 1;
    const playX = (this.timeSeconds / duration) * width;
    // Played part tinted in the accent colour; not yet generated part veiled.
    g.globalCompositeOperation = 'source-atop';
    g.fillStyle = '#ff7a59';
    g.fillRect(0, 0, playX, height);
    g.globalCompositeOperation = 'source-over';
    const genX = (Math.min(this.generatedSeconds, duration) / duration) * width;
    if (genX < width) {
      g.fillStyle = 'rgba(21, 23, 28, 0.6)';
      g.fillRect(genX, 0, width - genX, height);
    }
    if (this.marks) this.drawMarks(g, duration, ratio);
    g.fillStyle = '#ffffff';
    g.fillRect(Math.round(playX - ratio), 0, Math.max(2, Math.round(2 * ratio)), height);
  }

  private drawMarks(g: CanvasRenderingContext2D, duration: number, ratio: number): void {
    const { width, height } = this.canvas;
    const marks = this.marks!;
    const r = Math.max(2, Math.round(2.5 * ratio));
    marks.timesSeconds.forEach((t, i) => {
      const x = (t / duration) * width;
      const edited = marks.edited.has(i);
      if (!edited && i !== marks.selected) return;
      g.fillStyle = edited ? '#7bdff2' : 'rgba(255, 255, 255, 0.35)';
      g.fillRect(Math.round(x - ratio / 2), r * 2, Math.max(1, Math.round(ratio)), height - r * 4);
      g.beginPath();
      g.arc(x, height / 2, i === marks.selected ? r * 1.8 : r, 0, 2 * Math.PI);
      g.fill();
      if (i === marks.selected) {
        g.strokeStyle = '#ffffff';
        g.lineWidth = Math.max(1, ratio);
        g.stroke();
      }
    });
  }

  /** The editable beat whose mark is within BEAT_PICK_PX of `clientX`, or null. */
  private beatAtClientX(clientX: number): number | null {
    const duration = this.data?.durationSeconds ?? 0;
    if (!this.marks || !this.onPickBeat || duration <= 0) return null;
    const rect = this.element.getBoundingClientRect();
    let best: number | null = null;
    let bestPx = BEAT_PICK_PX;
    this.marks.timesSeconds.forEach((t, i) => {
      const px = Math.abs(rect.left + (t / duration) * rect.width - clientX);
      if (px <= bestPx) {
        bestPx = px;
        best = i;
      }
    });
    return best;
  }

  private timeAtClientX(clientX: number): number {
    const rect = this.element.getBoundingClientRect();
    const fraction = rect.width > 0 ? (clientX - rect.left) / rect.width : 0;
    return Math.min(1, Math.max(0, fraction)) * (this.data?.durationSeconds ?? 0);
  }

  private seekTo(timeSeconds: number): void {
    if (!this.data) return;
    this.onSeek(Math.min(this.data.durationSeconds, Math.max(0, timeSeconds)));
  }

  private readonly handlePointerDown = (event: PointerEvent): void => {
    if (!this.data) return;
    const beat = this.beatAtClientX(event.clientX);
    if (beat !== null) {
      this.onPickBeat?.(beat);
      return;
    }
    this.dragging = true;
    this.element.setPointerCapture(event.pointerId);
    this.seekTo(this.timeAtClientX(event.clientX));
  };

  private readonly handlePointerMove = (event: PointerEvent): void => {
    if (this.dragging) this.seekTo(this.timeAtClientX(event.clientX));
  };

  private readonly handlePointerUp = (event: PointerEvent): void => {
    if (!this.dragging) return;
    this.dragging = false;
    if (this.element.hasPointerCapture(event.pointerId)) this.element.releasePointerCapture(event.pointerId);
  };

  private readonly handleKeyDown = (event: KeyboardEvent): void => {
    if (!this.data) return;
    const steps: Record<string, number> = {
      ArrowLeft: -KEY_STEP_SECONDS,
      ArrowDown: -KEY_STEP_SECONDS,
      ArrowRight: KEY_STEP_SECONDS,
      ArrowUp: KEY_STEP_SECONDS,
      PageDown: -PAGE_STEP_SECONDS,
      PageUp: PAGE_STEP_SECONDS,
    };
    let target: number | null = null;
    if (event.key in steps) target = this.timeSeconds + steps[event.key];
    else if (event.key === 'Home') target = 0;
    else if (event.key === 'End') target = this.data.durationSeconds;
    if (target === null) return;
    event.preventDefault();
    event.stopPropagation();
    this.seekTo(target);
  };
}
