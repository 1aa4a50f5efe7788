// Page side of the offline demo: registers dist/sw.js (built pages only: the dev server,
// recognised by its hot-reload handle, has no sw.js) once the dance engine is up, and, when a new version has been installed and waits, offers
// "Reload to update". Accepting tells the waiting worker to take over, then reloads once.
import { showUpdateOffer } from './update-offer.ts';

async function register(): Promise<void> {
  const base = new URL(import.meta.env.BASE_URL, location.href);
  const registration = await navigator.serviceWorker.register(new URL('sw.js', base), { scope: base.pathname });
  let accepted = false;
  const offer = (waiting: ServiceWorker): void => {
    // No controller: this is the first install, which takes over by itself (clients.claim).
    if (!navigator.serviceWorker.controller) return;
    showUpdateOffer(() => {
      accepted = true;
      waiting.postMessage({ type: 'skip-waiting' });
    });
  };
  navigator.serviceWorker.addEventListener('controllerchange', () => {
    if (accepted) location.reload();
  });
  if (registration.waiting) offer(registration.waiting);
  registration.addEventListener('updatefound', () => {
    const installing = registration.installing;
    installing?.addEventListener('statechange', () => {
      if (installing.state === 'installed') offer(installing);
    });
  });
}

/**
 * Resolves once the app page's dance engine has started or failed (body[data-engine],
 * engine-status.ts), at once on pages without one: the first install hashes and stores
 * every file (42 MB with both onnxruntime builds), which would compete with the engine's
 * own start-up for the same cores (docs/JOURNEY.md).
 */
function engineSettled(): Promise<void> {
  const starting = (): boolean => document.body?.dataset.engine === 'starting';
  if (!starting()) return Promise.resolve();
  return new Promise((resolve) => {
    const observer = new MutationObserver(() => {
      if (starting()) return;
      observer.disconnect();
      resolve();
    });
    observer.observe(document.body, { attributes: true, attributeFilter: ['data-engine'] });
  });
}

// Not import.meta.env.PROD: a build started under NODE_ENV=test (vitest) is not "PROD".
if (!import.meta.hot && 'serviceWorker' in navigator) {
  engineSettled().then(register).catch((error: unknown) => {
    // Offline use is an extra: the page works online without it.
    console.warn('DanceAnyWay: offline mode unavailable:', error);
  });
}
