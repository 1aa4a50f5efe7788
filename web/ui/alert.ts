// The page's alert region: errors in plain words, with a way to dismiss them.
import { h } from './dom.ts';

export class AlertRegion {
  constructor(private readonly element: HTMLElement) {}

  show(message: string): void {
    const dismiss = h('button', { type: 'button', 'aria-label': 'Dismiss this message' }, ['Dismiss']);
    dismiss.addEventListener('click', () => this.clear());
    this.element.replaceChildren(h('p', {}, [message]), dismiss);
    this.element.hidden = false;
  }

  clear(): void {
    this.element.hidden = true;
    this.element.replaceChildren();
  }

  get message(): string | null {
    return this.element.hidden ? null : (this.element.querySelector('p')?.textContent ?? null);
  }
}

/** A plain-words message for anything thrown at the page; the raw text stays in the console. */
export function describeError(error: unknown): string {
  if (typeof error === 'object' && error !== null) {
    const userMessage = (error as { userMessage?: unknown }).userMessage;
    if (typeof userMessage === 'string' && userMessage) return userMessage;
  }
  if (error instanceof Error && error.message) return error.message;
  return 'Something went wrong. Reload the page and try again.';
}

export function isAbortError(error: unknown): boolean {
  if (error instanceof DOMException && error.name === 'AbortError') return true;
  if (typeof error === 'object' && error !== null) {
    const e = error as { name?: unknown; code?: unknown };
    return e.name === 'AbortError' || e.code === 'aborted';
  }
  return false;
}
