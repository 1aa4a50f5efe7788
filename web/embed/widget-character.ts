// The widget's character attribute: the default dancer, the stick figure, or a rig
// fetched from a URL (.glb / .gltf / .vrm). A rig that fails to load leaves the default
// dancer and a message; a newer choice made while a rig loads wins.
import { describeError } from '../ui/alert.ts';
import type { DanceStage } from '../ui/services.ts';
import { fetchBytes } from './fetch-bytes.ts';
import type { CharacterOption } from './options.ts';

export class WidgetCharacter {
  private work: AbortController | null = null;
  private key = '';

  constructor(
    /** The stage's character changed: draw again. */
    private readonly onChange: () => void,
    private readonly onFail: (message: string, cause: unknown) => void,
  ) {}

  /** A new stage: the next `apply` sets the character again. */
  reset(): void {
    this.key = '';
  }

  apply(stage: DanceStage, character: CharacterOption): void {
    const key = character.kind === 'url' ? character.url : character.kind;
    if (key === this.key) return;
    this.key = key;
    if (character.kind !== 'url') {
      stage.setCharacter(character.kind);
      this.onChange();
      return;
    }
    this.work?.abort();
    const work = new AbortController();
    this.work = work;
    fetchBytes(character.url, 'character', 'character', work.signal)
      .then((bytes) => stage.loadRig(new File([bytes], character.fileName)))
      .then(
        () => {
          if (this.key === key) stage.setCharacter('rig');
          else stage.setCharacter(this.key === 'stick' ? 'stick' : 'default');
          this.onChange();
        },
        (error: unknown) => {
          if (this.key !== key || work.signal.aborted) return;
          stage.setCharacter('default');
          this.onFail(describeError(error), error);
        },
      );
  }

  cancel(): void {
    this.work?.abort();
    this.work = null;
  }
}
