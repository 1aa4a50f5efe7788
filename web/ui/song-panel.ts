// The song card of the app page (index.html): the song's name, its facts (length, tempo,
// beats) as they become known, and the label of the button that picks another.
import { byId } from './elements.ts';
import { formatClock } from './format.ts';
import type { SongAnalysis } from './services.ts';

export class SongPanel {
  private readonly title = byId('song-title', HTMLParagraphElement);
  private readonly change = byId('change-song', HTMLButtonElement);
  private readonly duration = byId('fact-duration', HTMLElement);
  private readonly tempo = byId('fact-tempo', HTMLElement);
  private readonly beats = byId('fact-beats', HTMLElement);

  /** A song is being worked on: its name, facts unknown until decoded and analysed. */
  start(name: string): void {
    this.title.textContent = name;
    this.change.textContent = 'Choose another song…';
    this.facts(null, null);
  }

  /** No song: the start screen's labels. */
  clear(): void {
    this.title.textContent = 'No song yet';
    this.change.textContent = 'Choose a song…';
    this.facts(null, null);
  }

  facts(durationSeconds: number | null, analysis: SongAnalysis | null): void {
    this.duration.textContent = durationSeconds === null ? '–' : formatClock(durationSeconds);
    this.tempo.textContent = analysis && analysis.tempoBpm > 0 ? `${Math.round(analysis.tempoBpm)} BPM` : '–';
    this.beats.textContent = analysis ? String(analysis.beatTimesSeconds.length) : '–';
  }
}
