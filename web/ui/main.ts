// App entry point: composes the real services and starts the page.
import { writeBvh } from '../motion/bvh.ts';
import { writeDanceJson } from '../motion/export-json.ts';
import { App } from './app.ts';
import { WorkerSongAnalyzer } from './audio-service.ts';
import { WorkerGenerationService } from './generation-service.ts';
import { DanceViewStage } from './stage-service.ts';
import { ListenService } from './listen-service.ts';
import { byId } from './elements.ts';
import { markJourney } from '../util/journey-marks.ts';

markJourney('app:start');

const base = import.meta.env.BASE_URL;

const analyzer = new WorkerSongAnalyzer();
const generator = new WorkerGenerationService(new URL(`${base}models/`, location.href).href);
// Both workers start before the 3D stage is set up: their scripts, the models and the
// runtime load while WebGL starts. The App reports how they end (prepare is shared).
analyzer.prepare().catch(() => undefined);
generator.prepare().catch(() => undefined);
markJourney('app:workers-created');

const stage = new DanceViewStage();
const live = new ListenService(
  {
    stage,
    openAnalysis: (rate, onBatch, onError, samples) => analyzer.openLive(rate, onBatch, onError, samples),
    openDance: (seed) => generator.openLive(seed),
    beforeStart: () => {
      app.cancel(false);
      byId('empty-state', HTMLDivElement).hidden = true;
    },
    afterStop: () => {
      if (!document.querySelector('#song-title')?.textContent?.startsWith('No song')) return;
      byId('empty-state', HTMLDivElement).hidden = false;
    },
    showError: (message) => app.showError(message),
    announce: (message) => app.announce(message),
  },
  {
    button: byId('listen-button', HTMLButtonElement),
    panel: byId('live-panel', HTMLDivElement),
    readout: byId('live-readout', HTMLSpanElement),
    dot: byId('live-dot', HTMLSpanElement),
    stop: byId('stop-listening', HTMLButtonElement),
  },
);

// The song card's Listen, beside its song picker, once a song has replaced the start screen.
byId('listen-again', HTMLButtonElement).addEventListener('click', () => void live.start());

const app = new App({
  analyzer,
  generator,
  stage,
  live,
  writers: { bvh: writeBvh, json: writeDanceJson },
  demoSongUrl: new URL(`${base}songs/groove-120.mp3`, location.href).href,
  demoSongName: 'Demo song: groove-120',
});

window.addEventListener('pagehide', () => app.dispose(), { once: true });
