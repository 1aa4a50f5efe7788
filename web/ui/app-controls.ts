// The app page's controls: its buttons, the file chooser, drops on the page and the
// keyboard, each wired to what the app does (app.ts). Returns what undoes the page-wide
// listeners (the buttons go with the page).
import { installPageDrop } from './drop.ts';
import { byId } from './elements.ts';
import { installShortcuts } from './shortcuts.ts';

export interface AppActions {
  loadFile(file: File): void;
  loadDemo(): void;
  loadRig(file: File): void;
  cancel(): void;
  togglePlay(): void;
  /** A new dance (new seed), if the button allows one now. */
  newDance(): void;
  copyLink(): void;
  seekBy(deltaSeconds: number): void;
  seekTo(where: 'start' | 'end'): void;
  toggleCamera(): void;
}

export function wireAppControls(actions: AppActions): Array<() => void> {
  const songInput = byId('song-input', HTMLInputElement);
  const helpDialog = byId('help-dialog', HTMLDialogElement);
  const on = <K extends keyof HTMLElementEventMap>(el: HTMLElement, type: K, fn: (e: HTMLElementEventMap[K]) => void): void => {
    el.addEventListener(type, fn);
  };
  on(byId('pick-song', HTMLButtonElement), 'click', () => songInput.click());
  on(byId('change-song', HTMLButtonElement), 'click', () => songInput.click());
  on(byId('demo-song', HTMLButtonElement), 'click', () => actions.loadDemo());
  on(byId('cancel-button', HTMLButtonElement), 'click', () => actions.cancel());
  on(songInput, 'change', () => {
    const file = songInput.files?.[0];
    songInput.value = '';
    if (file) actions.loadFile(file);
  });
  on(byId('play-button', HTMLButtonElement), 'click', () => actions.togglePlay());
  on(byId('new-dance', HTMLButtonElement), 'click', () => actions.newDance());
  on(byId('copy-link', HTMLButtonElement), 'click', () => actions.copyLink());
  on(byId('help-button', HTMLButtonElement), 'click', () => helpDialog.showModal());
  on(byId('help-close', HTMLButtonElement), 'click', () => helpDialog.close());
  return [
    installPageDrop(window, byId('drop-overlay', HTMLDivElement), { onSong: (file) => actions.loadFile(file), onRig: (file) => actions.loadRig(file) }),
    installShortcuts(window, {
      togglePlay: () => actions.togglePlay(),
      seekBy: (d) => actions.seekBy(d),
      seekTo: (where) => actions.seekTo(where),
      newDance: () => actions.newDance(),
      toggleCamera: () => actions.toggleCamera(),
      openHelp: () => helpDialog.showModal(),
      cancel: () => actions.cancel(),
    }),
  ];
}
