// App entry point: composes the real services and starts the page.
import { writeBvh } from '../motion/bvh.ts';
import { writeDanceJson } from '../motion/export-json.ts';
import { App } from './app.ts';
import { WorkerSongAnalyzer } from './audio-service.ts';
import { WorkerGenerationService } from './generation-service.ts';
import { DanceViewStage } from './stage-service.ts';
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

const app = new App({
  analyzer,
  generator,
  stage: new DanceViewStage(),
  writers: { bvh: writeBvh, json: writeDanceJson },
  demoSongUrl: new URL(`${base}songs/groove-120.mp3`, location.href).href,
  demoSongName: 'Demo song: groove-120',
});

window.addEventListener('pagehide', () => app.dispose(), { once: true });
