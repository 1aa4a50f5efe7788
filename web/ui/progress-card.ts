// The progress card: one row per stage (decoding, analysing, generating), each with its
// own bar, and a Cancel button. Once the dance can play, a small pill takes over.

export type StageName = 'decoding' | 'analysing' | 'generating';
const STAGES: readonly StageName[] = ['decoding', 'analysing', 'generating'];

export class ProgressCard {
  private readonly rows = new Map<StageName, { item: HTMLLIElement; bar: HTMLProgressElement }>();

  /** The stage last announced to screen readers (each is announced once, when it starts). */
  private announced: StageName | null = null;

  constructor(
    private readonly card: HTMLElement,
    private readonly songLine: HTMLElement,
    private readonly pill: HTMLElement,
    private readonly live: HTMLElement,
  ) {
    for (const stage of STAGES) {
      const item = card.querySelector<HTMLLIElement>(`li[data-stage="${stage}"]`);
      const bar = item?.querySelector('progress');
      if (!item || !bar) throw new Error(`index.html lacks the progress row for "${stage}"`);
      this.rows.set(stage, { item, bar });
    }
  }

  /** Shows the card for a new song, every stage pending. */
  start(songName: string, firstStage: StageName = 'decoding'): void {
    this.songLine.textContent = songName;
    const firstIndex = STAGES.indexOf(firstStage);
    STAGES.forEach((stage, index) => this.setRow(stage, index < firstIndex ? 'done' : 'pending', index < firstIndex ? 1 : 0));
    this.card.hidden = false;
    this.pill.hidden = true;
    this.announced = null;
  }

  /** Marks `stage` active at `fraction` (0..1), the ones before it done. */
  update(stage: StageName, fraction: number): void {
    const index = STAGES.indexOf(stage);
    if (this.announced !== stage && fraction < 1) {
      this.announced = stage;
      this.live.textContent = `${this.rows.get(stage)?.item.querySelector('.step-label')?.textContent ?? stage}…`;
    }
    STAGES.forEach((other, i) => {
      if (i < index) this.setRow(other, 'done', 1);
      else if (i === index) this.setRow(other, fraction >= 1 ? 'done' : 'active', fraction);
    });
  }

  /** The dance can play: hide the card; the pill tells how far generation is. */
  showPill(text: string): void {
    this.card.hidden = true;
    this.pill.textContent = text;
    this.pill.hidden = false;
  }

  hide(): void {
    this.card.hidden = true;
    this.pill.hidden = true;
  }

  get visible(): boolean {
    return !this.card.hidden;
  }

  private setRow(stage: StageName, state: 'pending' | 'active' | 'done', fraction: number): void {
    const row = this.rows.get(stage);
    if (!row) return;
    row.item.dataset.state = state;
    row.bar.value = Math.min(1, Math.max(0, fraction));
    row.bar.setAttribute('aria-valuetext', state === 'done' ? 'done' : `${Math.round(fraction * 100)} percent`);
  }
}
