// Undo and redo over whole edit lists: each step is the list before and after, so
// undoing hands the engine the exact previous list and it regenerates the same dance.
import type { DanceEdits } from '../generation/edits.ts';

export class EditHistory {
  private readonly past: DanceEdits[] = [];
  private readonly future: DanceEdits[] = [];

  constructor(private current: DanceEdits = []) {}

  get edits(): DanceEdits {
    return this.current;
  }

  get canUndo(): boolean {
    return this.past.length > 0;
  }

  get canRedo(): boolean {
    return this.future.length > 0;
  }

  /** A new list after the current one; what could be redone is dropped. */
  push(next: DanceEdits): void {
    this.past.push(this.current);
    this.future.length = 0;
    this.current = next;
  }

  /** The list to go back to (it becomes current), or null with nothing to undo. */
  undo(): DanceEdits | null {
    const previous = this.past.pop();
    if (previous === undefined) return null;
    this.future.push(this.current);
    this.current = previous;
    return previous;
  }

  redo(): DanceEdits | null {
    const next = this.future.pop();
    if (next === undefined) return null;
    this.past.push(this.current);
    this.current = next;
    return next;
  }

  /** Starts again from `edits` (a new dance): nothing to undo or redo. */
  reset(edits: DanceEdits = []): void {
    this.past.length = 0;
    this.future.length = 0;
    this.current = edits;
  }
}
