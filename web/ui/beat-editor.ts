// The Choreograph card: pick a beat (its mark on the timeline, the Previous/Next beat
// buttons, or "," and "."), see the character in the pose BPS gave it and in the
// alternatives (other noise draws for that window, the mirror image), choose one, and the
// worker regenerates only the windows it touches. Undo/redo step through whole edit
// lists; a locked edit is carried into the next "New dance" as the pose it holds.
import type { DanceMotion } from '../motion/types.ts';
import {
  alternativeDrawSeeds, editsFromUrl, editsToUrl, quantizePose, sameChoice, withEdit, withoutEdit, writeEditsFile,
  type BeatEdit, type DanceEdits, type EditChoice,
} from '../generation/edits.ts';
import type { AlternativesInfo } from '../generation/protocol.ts';
import { saveText } from '../export/download.ts';
import { describeError } from './alert.ts';
import { h } from './dom.ts';
import { EditHistory } from './edit-history.ts';
import { byId } from './elements.ts';
import { fileStem, formatClock } from './format.ts';
import type { DanceEditing, DanceStage } from './services.ts';
import { ownsKey } from './shortcuts.ts';
import type { Timeline } from './timeline.ts';

/** Alternatives offered besides the generated pose and the mirror (the issue asks ≥ 4). */
export const ALTERNATIVE_DRAWS = 4;
const THUMB_WIDTH_PX = 72;
const THUMB_HEIGHT_PX = 96;

export interface BeatEditorHost {
  readonly stage: DanceStage;
  readonly timeline: Timeline;
  pause(): void;
  seek(timeSeconds: number): void;
  /** The playhead, seconds. */
  timeSeconds(): number;
  /** The dance's frames changed in place: the view must read them again. */
  motionChanged(): void;
  /** The edit list changed: the address bar follows. */
  editsChanged(): void;
  showError(message: string): void;
}

export interface EditableDanceInfo {
  readonly motion: DanceMotion;
  readonly editing: DanceEditing;
  readonly seed: number;
  readonly songName: string;
}

interface Tile {
  readonly button: HTMLButtonElement;
  readonly canvas: HTMLCanvasElement;
  /** The choice this tile stands for; null = no edit (the generated pose), 'kept' = a held pose. */
  choice: EditChoice | null | 'kept';
}

export class BeatEditor {
  private readonly card = byId('editor-card', HTMLElement);
  private readonly status = byId('editor-status', HTMLParagraphElement);
  private readonly live = byId('editor-live', HTMLParagraphElement);
  private readonly prevButton = byId('beat-prev', HTMLButtonElement);
  private readonly nextButton = byId('beat-next', HTMLButtonElement);
  private readonly lockBox = byId('edit-lock', HTMLInputElement);
  private readonly undoButton = byId('edit-undo', HTMLButtonElement);
  private readonly redoButton = byId('edit-redo', HTMLButtonElement);
  private readonly saveButton = byId('edits-save', HTMLButtonElement);
  private readonly tiles: Tile[] = [];
  private readonly history = new EditHistory();
  private dance: EditableDanceInfo | null = null;
  private beats: number[] = [];
  private selected: number | null = null;
  private alternatives: AlternativesInfo | null = null;
  private request = 0;
  private busy = false;
  /** Edits for the next dance generated (a link's raw list, or locked ones carried over). */
  private pending: unknown = undefined;
  /** Why a link's `edits=` could not be read, said once the dance is there. */
  private linkError: string | null = null;
  private readonly removeKeys: () => void;

  constructor(private readonly host: BeatEditorHost) {
    const labels = ['Generated pose', ...Array.from({ length: ALTERNATIVE_DRAWS }, (_, i) => `Another draw ${i + 1}`), 'Mirrored pose', 'Kept pose'];
    const short = ['Generated', ...Array.from({ length: ALTERNATIVE_DRAWS }, (_, i) => `Draw ${i + 1}`), 'Mirror', 'Kept'];
    const group = byId('pose-choices', HTMLDivElement);
    labels.forEach((label, i) => {
      const canvas = h('canvas', { width: THUMB_WIDTH_PX, height: THUMB_HEIGHT_PX, 'aria-hidden': 'true' });
      const button = h('button', { type: 'button', class: 'pose-choice', 'aria-label': label, 'aria-pressed': 'false', disabled: true }, [canvas, h('span', {}, [short[i]])]);
      button.addEventListener('click', () => void this.choose(i));
      group.append(button);
      this.tiles.push({ button, canvas, choice: null });
    });
    this.prevButton.addEventListener('click', () => void this.step(-1));
    this.nextButton.addEventListener('click', () => void this.step(1));
    this.undoButton.addEventListener('click', () => void this.undo());
    this.redoButton.addEventListener('click', () => void this.redo());
    this.lockBox.addEventListener('change', () => void this.setLocked(this.lockBox.checked));
    this.saveButton.addEventListener('click', () => this.save());
    host.timeline.onPickBeat = (i) => void this.select(i);
    const onKey = (event: KeyboardEvent): void => this.handleKey(event);
    window.addEventListener('keydown', onKey);
    this.removeKeys = () => window.removeEventListener('keydown', onKey);
    this.refresh();
  }

  /** Edits the next generated dance starts with: a link's value, or the locked ones kept. */
  setPending(edits: unknown): void {
    this.pending = edits;
  }

  /** The link's `edits=` value (raw: the worker checks it against the song), if any. */
  setPendingFromUrl(value: string | null | undefined): void {
    const edits = value ? editsFromUrl(value) : undefined;
    this.linkError = edits === null
      ? "This link's beat edits (edits=…) are cut or garbled, so the dance is shown without them. Copy the whole link again."
      : null;
    this.pending = edits ?? undefined;
  }

  takePending(): unknown {
    const edits = this.pending;
    this.pending = undefined;
    return edits;
  }

  /** The `edits=` value for the address bar, or null. */
  get urlValue(): string | null {
    if (this.dance) return this.history.edits.length ? editsToUrl(this.history.edits) : null;
    const waiting = Array.isArray(this.pending) ? (this.pending as DanceEdits) : null;
    return waiting?.length ? editsToUrl(waiting) : null;
  }

  get edits(): DanceEdits {
    return this.history.edits;
  }

  /** A finished dance to edit. */
  attach(dance: EditableDanceInfo): void {
    this.dance = dance;
    this.beats = Array.from(dance.editing.editableBeatFrames).sort((a, b) => a - b);
    this.history.reset(dance.editing.edits);
    this.selected = null;
    this.alternatives = null;
    const error = dance.editing.editsError ?? this.linkError;
    this.linkError = null;
    if (error) this.host.showError(error);
    // Only a changed address is written: a new URL makes the browser ask for the page icon.
    if (new URLSearchParams(location.search).get('edits') !== this.urlValue) this.host.editsChanged();
    this.refresh();
  }

  detach(): void {
    this.dance = null;
    this.beats = [];
    this.selected = null;
    this.alternatives = null;
    this.request++;
    this.refresh();
  }

  /** The locked edits, each as the pose it holds now, for a dance with another seed. */
  async lockedForNewDance(): Promise<DanceEdits> {
    const dance = this.dance;
    if (!dance) return [];
    const kept: BeatEdit[] = [];
    for (const e of this.history.edits.filter((x) => x.locked)) {
      const c = e.choice;
      if (c !== 'mirror' && 'pose' in c) kept.push(e);
      else kept.push({ ...e, choice: { pose: quantizePose((await dance.editing.alternatives(e.beatFrame, [])).currentBones) } });
    }
    return kept;
  }

  /** Selects the editable beat before (−1) or after (+1) the selected one, or the playhead. */
  async step(direction: -1 | 1): Promise<void> {
    if (!this.dance || this.beats.length === 0) return;
    let next: number;
    if (this.selected !== null) next = this.selected + direction;
    else {
      const playhead = Math.round(this.host.timeSeconds() * this.dance.motion.fps);
      const after = this.beats.findIndex((f) => f > playhead);
      const before = this.beats.filter((f) => f < playhead).length - 1;
      next = direction > 0 ? after : before;
    }
    if (next < 0 || next >= this.beats.length) return;
    await this.select(next);
  }

  /** Selects beat `index` (of the editable beats): the view pauses on it, the choices load. */
  async select(index: number): Promise<void> {
    const dance = this.dance;
    if (!dance || index < 0 || index >= this.beats.length) return;
    this.selected = index;
    this.alternatives = null;
    const frame = this.beats[index];
    this.host.pause();
    this.host.seek(frame / dance.motion.fps);
    this.refresh();
    await this.loadAlternatives();
  }

  dispose(): void {
    this.removeKeys();
  }

  private async loadAlternatives(): Promise<void> {
    const dance = this.dance;
    if (!dance || this.selected === null) return;
    const frame = this.beats[this.selected];
    const request = ++this.request;
    try {
      const drawSeeds = alternativeDrawSeeds(dance.seed, frame, ALTERNATIVE_DRAWS);
      const alt = await dance.editing.alternatives(frame, drawSeeds);
      if (request !== this.request) return;
      this.alternatives = alt;
      const poses = [alt.generated, ...alt.draws, alt.mirror, alt.current];
      await this.host.stage.drawPoses(poses, this.tiles.map((t) => t.canvas));
      if (request !== this.request) return;
      this.tiles[0].choice = null;
      drawSeeds.forEach((drawSeed, i) => { this.tiles[1 + i].choice = { drawSeed }; });
      this.tiles[ALTERNATIVE_DRAWS + 1].choice = 'mirror';
      this.tiles[ALTERNATIVE_DRAWS + 2].choice = 'kept';
    } catch (error) {
      if (request === this.request) this.host.showError(`The poses for this beat could not be made: ${describeError(error)}`);
    }
    this.refresh();
  }

  private editAt(frame: number): BeatEdit | undefined {
    return this.history.edits.find((e) => e.beatFrame === frame);
  }

  private async choose(tileIndex: number): Promise<void> {
    const tile = this.tiles[tileIndex];
    const alt = this.alternatives;
    if (!this.dance || this.selected === null || this.busy || tile.choice === 'kept' || alt?.beatFrame !== this.beats[this.selected]) return;
    const frame = alt.beatFrame;
    const old = this.editAt(frame);
    const next = tile.choice === null
      ? withoutEdit(this.history.edits, frame)
      : withEdit(this.history.edits, { window: alt.window, beatFrame: frame, choice: tile.choice, locked: old?.locked ?? false });
    if (next === this.history.edits || (old && tile.choice !== null && sameChoice(old.choice, tile.choice))) return;
    await this.apply(next, 'push', tile.button.getAttribute('aria-label') ?? '');
  }

  private async setLocked(locked: boolean): Promise<void> {
    if (this.selected === null) return;
    const old = this.editAt(this.beats[this.selected]);
    if (!old) return;
    await this.apply(withEdit(this.history.edits, { ...old, locked }), 'push', locked ? 'Locked' : 'Unlocked');
  }

  private async undo(): Promise<void> {
    if (this.busy || !this.history.canUndo) return;
    await this.apply(this.history.undo()!, 'moved', 'Undone');
  }

  private async redo(): Promise<void> {
    if (this.busy || !this.history.canRedo) return;
    await this.apply(this.history.redo()!, 'moved', 'Redone');
  }

  /** Hands the engine a whole edit list; `push` records it, `moved` means undo/redo did. */
  private async apply(edits: DanceEdits, record: 'push' | 'moved', what: string): Promise<void> {
    const dance = this.dance;
    if (!dance) return;
    this.busy = true;
    this.refresh();
    const t0 = performance.now();
    try {
      const ranges = await dance.editing.edit(edits);
      if (this.dance !== dance) return;
      if (record === 'push') this.history.push(edits);
      this.host.motionChanged();
      const ms = performance.now() - t0;
      this.card.dataset.lastEditMs = ms.toFixed(1);
      const seconds = ranges.reduce((sum, r) => sum + r.frameCount, 0) / dance.motion.fps;
      this.live.textContent = `${what}. ${seconds > 0 ? `Regenerated ${seconds.toFixed(0)} s of the dance` : 'Nothing to regenerate'} in ${Math.round(ms)} ms.`;
      this.host.editsChanged();
    } catch (error) {
      // The engine kept the old list; so does the history (an undo/redo step goes back).
      if (record === 'moved') (what === 'Undone' ? this.history.redo() : this.history.undo());
      this.host.showError(`The edit could not be made: ${describeError(error)}`);
    } finally {
      this.busy = false;
    }
    if (this.selected !== null) {
      this.host.seek(this.beats[this.selected] / dance.motion.fps);
      await this.loadAlternatives();
    } else this.refresh();
  }

  private save(): void {
    const dance = this.dance;
    if (!dance) return;
    const frames = dance.motion.positions.length / (dance.motion.skeleton.parents.length * 3);
    const name = `${fileStem(dance.songName)}-dance-${dance.seed}-edits.json`;
    saveText(writeEditsFile(dance.seed, frames, this.history.edits), name, 'application/json');
    this.live.textContent = `Saved ${name}: give it to "npm run dance -- <song> --seed ${dance.seed} --edits ${name}" for the same dance.`;
  }

  private handleKey(event: KeyboardEvent): void {
    if (event.defaultPrevented || event.altKey || !this.dance || ownsKey(event.target, event.key)) return;
    if (document.querySelector('dialog[open]')) return;
    const mod = event.ctrlKey || event.metaKey;
    const key = event.key.toLowerCase();
    if (mod && key === 'z') void (event.shiftKey ? this.redo() : this.undo());
    else if (mod && key === 'y') void this.redo();
    else if (!mod && event.key === ',') void this.step(-1);
    else if (!mod && event.key === '.') void this.step(1);
    else return;
    event.preventDefault();
  }

  private refresh(): void {
    const dance = this.dance;
    const frame = this.selected === null ? null : this.beats[this.selected];
    const edit = frame === null ? undefined : this.editAt(frame);
    const ready = dance !== null && frame !== null && this.alternatives?.beatFrame === frame;
    this.tiles.forEach((tile, i) => {
      const kept = i === this.tiles.length - 1;
      const pressed = ready && (kept
        ? edit !== undefined && edit.choice !== 'mirror' && 'pose' in edit.choice
        : tile.choice === null ? edit === undefined : edit !== undefined && tile.choice !== 'kept' && sameChoice(edit.choice, tile.choice));
      tile.button.hidden = kept && !pressed;
      tile.button.disabled = !ready || this.busy;
      tile.button.setAttribute('aria-pressed', String(pressed));
    });
    this.prevButton.disabled = !dance || this.beats.length === 0 || this.selected === 0;
    this.nextButton.disabled = !dance || this.beats.length === 0 || this.selected === this.beats.length - 1;
    this.lockBox.disabled = !edit || this.busy;
    // While an edit is being applied the box keeps what the user just clicked (setting it
    // back to the old state until the engine answers made it flicker, and a quick second
    // look saw the click undone); once applied it shows the edit's state.
    if (!this.busy) this.lockBox.checked = edit?.locked ?? false;
    this.undoButton.disabled = !dance || !this.history.canUndo || this.busy;
    this.redoButton.disabled = !dance || !this.history.canRedo || this.busy;
    this.saveButton.disabled = !dance || this.history.edits.length === 0;
    this.card.setAttribute('aria-busy', String(this.busy));
    if (!dance) this.status.textContent = 'Once the dance is generated, pick a beat to give it another pose.';
    else if (frame === null) this.status.textContent = `${this.beats.length} beats can take another pose: click a beat's mark on the timeline, or press , and . to step through them.`;
    else this.status.textContent = `Beat ${this.selected! + 1} of ${this.beats.length}, at ${formatClock(frame / dance.motion.fps)}${edit ? ' (edited)' : ''}.`;
    const editedFrames = new Set(this.history.edits.map((e) => e.beatFrame));
    this.host.timeline.setBeatMarks(dance ? {
      timesSeconds: this.beats.map((f) => f / dance.motion.fps),
      edited: new Set(this.beats.flatMap((f, i) => (editedFrames.has(f) ? [i] : []))),
      selected: this.selected,
    } : null);
  }
}
