// The widget's shadow DOM: the 3D canvas, a status line with a progress bar, a big Play
// button, (with the controls attribute) play/pause, a seek slider and the time, and (with
// the listen attribute) a Listen button with live mode's readout and Stop.
// Built with createElement + textContent only: no markup strings, nothing inline for CSP.
import widgetCss from './widget.css?inline';

let sharedSheet: CSSStyleSheet | null = null;

/** One constructed sheet for every widget on the page (adoptedStyleSheets, allowed under CSP). */
function widgetSheet(): CSSStyleSheet {
  if (!sharedSheet) {
    sharedSheet = new CSSStyleSheet();
    sharedSheet.replaceSync(widgetCss);
  }
  return sharedSheet;
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, className: string, parent?: HTMLElement): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  node.className = className;
  parent?.append(node);
  return node;
}

function clockText(seconds: number): string {
  const s = Math.max(0, Math.floor(seconds));
  return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, '0')}`;
}

export interface ViewActions {
  togglePlay(): void;
  seek(timeSeconds: number): void;
}

/** Live mode's elements (web/ui/listen-service.ts drives them). */
export interface LiveControls {
  readonly button: HTMLButtonElement;
  readonly panel: HTMLElement;
  readonly readout: HTMLElement;
  readonly dot: HTMLElement;
  readonly stop: HTMLButtonElement;
}

export class ShadowView {
  readonly root: HTMLDivElement;
  private readonly viewport: HTMLDivElement;
  private readonly status: HTMLDivElement;
  private readonly message: HTMLParagraphElement;
  private readonly barFill: HTMLDivElement;
  private readonly bigPlay: HTMLButtonElement;
  private readonly controls: HTMLDivElement;
  private readonly playButton: HTMLButtonElement;
  private readonly seekInput: HTMLInputElement;
  private readonly time: HTMLSpanElement;
  private seeking = false;
  private lastTimeText = '';
  private live: LiveControls | null = null;

  constructor(shadow: ShadowRoot, actions: ViewActions) {
    shadow.adoptedStyleSheets = [widgetSheet()];
    this.root = el('div', 'root');
    this.root.setAttribute('part', 'root');
    this.viewport = el('div', 'viewport', this.root);
    this.status = el('div', 'status', this.root);
    this.status.setAttribute('role', 'status');
    this.status.setAttribute('aria-live', 'polite');
    this.message = el('p', 'message', this.status);
    this.barFill = el('div', 'bar-fill', el('div', 'bar', this.status));
    this.bigPlay = el('button', 'big-play', this.root);
    this.bigPlay.type = 'button';
    this.bigPlay.textContent = '▶';
    this.bigPlay.setAttribute('aria-label', 'Play the dance');
    this.bigPlay.hidden = true;
    this.bigPlay.addEventListener('click', () => actions.togglePlay());
    this.controls = el('div', 'controls', this.root);
    this.controls.hidden = true;
    this.playButton = el('button', 'play', this.controls);
    this.playButton.type = 'button';
    this.playButton.addEventListener('click', () => actions.togglePlay());
    this.seekInput = el('input', 'seek', this.controls);
    this.seekInput.type = 'range';
    this.seekInput.min = '0';
    this.seekInput.step = '0.01';
    this.seekInput.value = '0';
    this.seekInput.setAttribute('aria-label', 'Song position');
    this.seekInput.addEventListener('input', () => {
      this.seeking = true;
      actions.seek(Number(this.seekInput.value));
    });
    this.seekInput.addEventListener('change', () => {
      this.seeking = false;
    });
    this.time = el('span', 'time', this.controls);
    shadow.append(this.root);
    this.setPlayable(false);
    this.setPlaying(false);
  }

  /** The Listen button and the live readout, made on first use; `showListen` shows them. */
  liveControls(): LiveControls {
    if (this.live) return this.live;
    const bar = el('div', 'live', this.root);
    const button = el('button', 'listen', bar);
    button.type = 'button';
    button.textContent = 'Listen';
    button.title = 'Dance to the music in the room: asks for the microphone only to hear the beat; nothing is recorded or sent.';
    button.setAttribute('aria-pressed', 'false');
    const panel = el('div', 'live-panel', bar);
    panel.hidden = true;
    const dot = el('span', 'live-dot', panel);
    dot.setAttribute('aria-hidden', 'true');
    const readout = el('span', 'live-readout', panel);
    readout.setAttribute('role', 'status');
    readout.dataset.mode = 'off';
    const stop = el('button', 'stop-listening', panel);
    stop.type = 'button';
    stop.textContent = 'Stop';
    stop.setAttribute('aria-label', 'Stop listening');
    bar.hidden = true;
    this.live = { button, panel, readout, dot, stop };
    return this.live;
  }

  showListen(visible: boolean): void {
    if (this.live?.button.parentElement) this.live.button.parentElement.hidden = !visible;
  }

  setCanvas(canvas: HTMLCanvasElement): void {
    this.viewport.replaceChildren(canvas);
  }

  showControls(visible: boolean): void {
    this.controls.hidden = !visible;
    this.root.classList.toggle('with-controls', visible);
  }

  /** Loading: the stage in words and how far it is. */
  showProgress(text: string, fraction: number): void {
    this.status.classList.remove('failed');
    this.status.hidden = false;
    this.message.textContent = text;
    this.barFill.style.transform = `scaleX(${Math.min(1, Math.max(0, fraction)).toFixed(3)})`;
  }

  showError(message: string): void {
    this.status.classList.add('failed');
    this.status.hidden = false;
    this.message.textContent = message;
  }

  hideStatus(): void {
    this.status.hidden = true;
  }

  /** Whether a dance exists to play; `offerPlay` shows the big button (no autoplay). */
  setPlayable(playable: boolean, offerPlay = false): void {
    this.playButton.disabled = !playable;
    this.seekInput.disabled = !playable;
    this.bigPlay.hidden = !(playable && offerPlay);
  }

  setPlaying(playing: boolean): void {
    this.playButton.textContent = playing ? '❚❚' : '▶';
    this.playButton.setAttribute('aria-label', playing ? 'Pause' : 'Play');
    if (playing) this.bigPlay.hidden = true;
  }

  setDuration(durationSeconds: number): void {
    this.seekInput.max = String(durationSeconds);
  }

  /** Per frame: moves the slider and the time text (text only written when it changes). */
  showTime(timeSeconds: number, durationSeconds: number): void {
    if (this.controls.hidden) return;
    if (!this.seeking) this.seekInput.value = String(timeSeconds);
    const text = `${clockText(timeSeconds)} / ${clockText(durationSeconds)}`;
    if (text !== this.lastTimeText) {
      this.lastTimeText = text;
      this.time.textContent = text;
    }
  }
}
