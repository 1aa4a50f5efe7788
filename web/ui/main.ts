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

const app = new App({
  analyzer: new WorkerSongAnalyzer(),
  generator: new WorkerGenerationService(new URL(`${base}models/`, location.href).href),
  stage: new DanceViewStage(),
  writers: { bvh: writeBvh, json: writeDanceJson },
  demoSongUrl: new URL(`${base}songs/groove-120.mp3`, location.href).href,
  demoSongName: 'Demo song: groove-120',
});

window.addEventListener('pagehide', () => app.dispose(), { once: true });
