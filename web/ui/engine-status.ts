// Starts the analysis worker and the dance engine at page load (so a song later needs
// no request), and shows which backend runs the networks and why WebGPU was not used.
import { describeError, type AlertRegion } from './alert.ts';
import { byId } from './elements.ts';
import type { BackendInfo, DanceGenerationService, DanceStage, SongAnalyzer } from './services.ts';
import { markJourney } from '../util/journey-marks.ts';

/**
 * Sets `body[data-engine]` to starting → ready | error (tests and styles read it); resolves
 * once both are ready (after the `engine:ready` mark), rejects if either fails.
 */
export function startEngine(analyzer: SongAnalyzer, generator: DanceGenerationService, alert: AlertRegion): Promise<void> {
  const badge = byId('backend-badge', HTMLSpanElement);
  const detail = byId('backend-detail', HTMLParagraphElement);
  document.body.dataset.engine = 'starting';
  const analyzerReady = analyzer.prepare();
  const generatorReady = generator.prepare();
  const ready = Promise.all([analyzerReady, generatorReady]).then(
    () => {
      markJourney('engine:ready');
      document.body.dataset.engine = 'ready';
    },
    (error: unknown) => {
      document.body.dataset.engine = 'error';
      throw error;
    },
  );
  analyzerReady.catch((error: unknown) => alert.show(`The song analyser could not start: ${describeError(error)}`));
  generatorReady.then(
    (info: BackendInfo) => {
      const label = info.backend === 'webgpu' ? 'WebGPU' : 'WASM';
      badge.textContent = label;
      badge.dataset.backend = info.backend;
      const why = info.fallbackReason ? ` WebGPU was not used: ${info.fallbackReason}` : '';
      badge.title = `The dance networks run on ${label}.${why}`;
      badge.setAttribute('aria-label', `Network runtime: ${label}`);
      detail.textContent = info.backend === 'webgpu'
        ? 'Runs on WebGPU (your graphics card).'
        : 'Runs on WASM (your processor): WebGPU is not available here.';
      if (info.fallbackReason) {
        byId('backend-why-text', HTMLParagraphElement).textContent = info.fallbackReason;
        byId('backend-why', HTMLDetailsElement).hidden = false;
      }
    },
    (error: unknown) => {
      badge.textContent = 'Engine unavailable';
      badge.dataset.backend = 'error';
      badge.setAttribute('aria-label', 'Network runtime: unavailable');
      detail.textContent = 'The dance engine could not start.';
      alert.show(`The dance engine could not start: ${describeError(error)}`);
    },
  );
  return ready;
}

/** An idle page (no song given) this long after the engine is up compiles the trajectory worker's runtime. */
const HELPERS_IDLE_MS = 1500;

/**
 * Once the engine is up (`ready`), and if no song is in the works (`busy`), starts the
 * generator's helpers (the trajectory worker, docs/JOURNEY.md): its script and .wasm load
 * now, its compile after the next dance's first window, or now if the page is still idle
 * after HELPERS_IDLE_MS. With a song in the works the page starts them after that dance.
 */
export function startHelpersWhenIdle(ready: Promise<void>, generator: DanceGenerationService, busy: () => boolean): void {
  ready.then(() => {
    if (busy()) return;
    generator.startHelpers?.();
    setTimeout(() => {
      if (!busy()) generator.startHelpers?.({ load: true });
    }, HELPERS_IDLE_MS);
  }, () => undefined);
}

/**
 * Once the engine is up, and while no song is shown (`showingSong`), the default dancer is
 * built to the networks' proportions and drawn once, in an idle callback (docs/JOURNEY.md:
 * its 0.3–0.4 s build otherwise falls between a first song's first window and its Play button).
 */
export function prepareDancerOnceReady(generator: DanceGenerationService, stage: DanceStage, showingSong: () => boolean): void {
  generator.skeleton().then((skeleton) => {
    const prepare = (): void => {
      if (!showingSong()) stage.prepareSkeleton(skeleton);
    };
    if (typeof requestIdleCallback === 'function') requestIdleCallback(prepare, { timeout: 1000 });
    else setTimeout(prepare, 0);
  }, () => undefined);
}
