// Page-wide keyboard shortcuts (documented in the help dialog). They stay out of the
// way of controls that use the same keys: text fields, selects, radio groups, buttons
// (where Space presses the focused button). The timeline slider handles its own seek
// keys and stops them; Space on it still plays and pauses.

export interface ShortcutActions {
  togglePlay(): void;
  seekBy(deltaSeconds: number): void;
  seekTo(where: 'start' | 'end'): void;
  newDance(): void;
  toggleCamera(): void;
  openHelp(): void;
  cancel(): void;
}

export const SEEK_STEP_SECONDS = 5;

/** True when the focused control uses `key` itself (so a page shortcut must not). */
export function ownsKey(target: EventTarget | null, key: string): boolean {
  if (!(target instanceof HTMLElement)) return false;
  if (target.isContentEditable) return true;
  if (target instanceof HTMLTextAreaElement || target instanceof HTMLSelectElement) return true;
  if (target instanceof HTMLInputElement) {
    // Radios use the arrows; text fields use everything.
    return target.type !== 'radio' || key.startsWith('Arrow');
  }
  if (target instanceof HTMLButtonElement || target.tagName === 'SUMMARY') return key === ' ' || key === 'Enter';
  return false;
}

export function installShortcuts(target: Window, actions: ShortcutActions): () => void {
  const onKeyDown = (event: KeyboardEvent): void => {
    if (event.defaultPrevented || event.ctrlKey || event.metaKey || event.altKey) return;
    if (ownsKey(event.target, event.key)) return;
    // An open modal dialog keeps its keys (Esc closes it natively).
    if (document.querySelector('dialog[open]')) return;
    let handled = true;
    switch (event.key) {
      case ' ': actions.togglePlay(); break;
      case 'ArrowLeft': actions.seekBy(-SEEK_STEP_SECONDS); break;
      case 'ArrowRight': actions.seekBy(SEEK_STEP_SECONDS); break;
      case 'Home': actions.seekTo('start'); break;
      case 'End': actions.seekTo('end'); break;
      case 'n': case 'N': actions.newDance(); break;
      case 'f': case 'F': actions.toggleCamera(); break;
      case '?': actions.openHelp(); break;
      case 'Escape': actions.cancel(); break;
      default: handled = false;
    }
    if (handled) event.preventDefault();
  };
  target.addEventListener('keydown', onKeyDown);
  return () => target.removeEventListener('keydown', onKeyDown);
}
