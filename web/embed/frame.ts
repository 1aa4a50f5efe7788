// The iframe embed page (embed.html?src=…&seed=…&character=…&autoplay&controls&models=…):
// one <dance-anyway> filling the frame, its options copied from the query string, its
// events forwarded to the embedding page as messages { source: 'dance-anyway', type, detail }.
import { defineDanceAnyway } from './element.ts';
import { WIDGET_ATTRIBUTES } from './options.ts';

defineDanceAnyway();
const params = new URLSearchParams(location.search);
const widget = document.createElement('dance-anyway');
for (const name of WIDGET_ATTRIBUTES) {
  const value = params.get(name);
  if (value !== null) widget.setAttribute(name, value);
}
widget.setAttribute('aria-label', params.get('title') ?? 'A dancer moving to a song');
if (window.parent !== window) {
  for (const type of ['ready', 'progress', 'error', 'ended']) {
    widget.addEventListener(type, (event) => {
      const detail: unknown = (event as CustomEvent<unknown>).detail;
      // Nothing secret crosses: the options the embedder chose and the widget's state.
      window.parent.postMessage({ source: 'dance-anyway', type, detail }, '*');
    });
  }
}
document.body.prepend(widget);
