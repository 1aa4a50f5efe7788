// The docs page: the options form drives the snippets (script tag, npm, iframe; text
// only, via textContent) and the live preview; Copy puts a snippet on the clipboard.
import { defineDanceAnyway } from './element.ts';
import { iframeSnippet, npmSnippets, scriptSnippet, type SnippetOptions } from './snippets.ts';
// The one version of the app and the package (the root package.json's).
import { version } from '../../package.json';

function byId<T extends HTMLElement>(id: string, type: { new (): T }): T {
  const element = document.getElementById(id);
  if (!(element instanceof type)) throw new Error(`docs.html: #${id} is missing or not a ${type.name}`);
  return element;
}

const base = new URL(import.meta.env.BASE_URL, location.href);
const libraryUrl = new URL('lib/dance-anyway.js', base).href;
const embedPageUrl = new URL('embed.html', base).href;
const form = byId('snippet-form', HTMLFormElement);
const src = byId('opt-src', HTMLInputElement);
const character = byId('opt-character', HTMLSelectElement);
const rig = byId('opt-rig', HTMLInputElement);
const rigLabel = byId('opt-rig-label', HTMLLabelElement);
const seed = byId('opt-seed', HTMLInputElement);
const width = byId('opt-width', HTMLInputElement);
const height = byId('opt-height', HTMLInputElement);
const controls = byId('opt-controls', HTMLInputElement);
const autoplay = byId('opt-autoplay', HTMLInputElement);
const status = byId('copy-status', HTMLParagraphElement);
const preview = byId('preview', HTMLDivElement);

function clampPx(input: HTMLInputElement, fallback: number): number {
  const value = Number(input.value);
  return Number.isFinite(value) && value >= 120 ? Math.min(4000, value) : fallback;
}

function currentOptions(): SnippetOptions {
  return {
    src: src.value.trim(),
    character: character.value === 'url' ? rig.value.trim() : character.value,
    seed: seed.value.trim(),
    autoplay: autoplay.checked,
    controls: controls.checked,
    models: '',
    widthPx: clampPx(width, 480),
    heightPx: clampPx(height, 360),
  };
}

function render(): void {
  rigLabel.hidden = character.value !== 'url';
  const options = currentOptions();
  byId('script-snippet', HTMLElement).textContent = scriptSnippet(libraryUrl, options);
  byId('iframe-snippet', HTMLElement).textContent = iframeSnippet(embedPageUrl, options);
  const npm = npmSnippets(version, options);
  byId('npm-install', HTMLElement).textContent = npm.install;
  byId('npm-pack', HTMLElement).textContent = npm.pack;
  byId('npm-install-tarball', HTMLElement).textContent = npm.installTarball;
  byId('npm-import', HTMLElement).textContent = npm.importLine;
  byId('npm-element', HTMLElement).textContent = npm.element;
}

function showPreview(): void {
  defineDanceAnyway();
  const options = currentOptions();
  const widget = document.createElement('dance-anyway');
  widget.setAttribute('src', options.src);
  if (options.character && options.character !== 'default') widget.setAttribute('character', options.character);
  if (options.seed) widget.setAttribute('seed', options.seed);
  if (options.autoplay) widget.setAttribute('autoplay', '');
  if (options.controls) widget.setAttribute('controls', '');
  widget.style.width = `${options.widthPx}px`;
  widget.style.height = `${options.heightPx}px`;
  widget.style.maxWidth = '100%';
  preview.replaceChildren(widget);
}

async function copy(button: HTMLButtonElement): Promise<void> {
  const code = document.getElementById(button.dataset.copy ?? '');
  const text = code?.textContent ?? '';
  try {
    await navigator.clipboard.writeText(text);
    status.textContent = 'Copied to the clipboard.';
  } catch {
    status.textContent = 'The browser did not allow copying: select the snippet and copy it by hand.';
  }
}

async function demoSongUrl(): Promise<string> {
  const fallback = new URL('songs/groove-120.mp3', base).href;
  try {
    const index = (await (await fetch(new URL('songs/songs.json', base))).json()) as { demo?: string; songs?: { name?: string; audioFile?: string }[] };
    const demo = index.songs?.find((s) => s.name === index.demo);
    return demo?.audioFile ? new URL(`songs/${demo.audioFile}`, base).href : fallback;
  } catch {
    return fallback;
  }
}

form.addEventListener('input', render);
form.addEventListener('submit', (event) => event.preventDefault());
for (const button of document.querySelectorAll<HTMLButtonElement>('button.copy')) button.addEventListener('click', () => void copy(button));
byId('preview-button', HTMLButtonElement).addEventListener('click', showPreview);
render();
void demoSongUrl().then((url) => {
  if (!src.value) src.value = url;
  render();
});
