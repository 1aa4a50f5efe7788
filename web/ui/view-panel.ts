// The View card: which character dances (default, stick figure, a rig the user brings)
// and how the camera moves (follow the dancer, or orbit a fixed centre).
import { describeError } from './alert.ts';
import { byId, queryAll } from './elements.ts';
import type { CameraMode, CharacterChoice, DanceStage } from './services.ts';

export interface ViewPanelHost {
  invalidate(): void;
  announce(text: string): void;
  clearAlert(): void;
  showError(message: string): void;
}

export class ViewPanel {
  private readonly rigInput = byId('rig-input', HTMLInputElement);

  constructor(private readonly stage: DanceStage, private readonly host: ViewPanelHost) {
    byId('pick-rig', HTMLButtonElement).addEventListener('click', () => this.rigInput.click());
    this.rigInput.addEventListener('change', () => {
      const file = this.rigInput.files?.[0];
      this.rigInput.value = '';
      if (file) void this.loadRig(file);
    });
    for (const radio of this.radios('character')) {
      radio.addEventListener('change', () => { if (radio.checked) this.setCharacter(radio.value as CharacterChoice); });
    }
    for (const radio of this.radios('camera')) {
      radio.addEventListener('change', () => { if (radio.checked) this.setCamera(radio.value as CameraMode); });
    }
    stage.setCameraMode(this.checked('camera') === 'orbit' ? 'orbit' : 'follow');
    stage.setCharacter('default');
  }

  toggleCamera(): void {
    this.setCamera(this.checked('camera') === 'follow' ? 'orbit' : 'follow');
  }

  async loadRig(file: File): Promise<void> {
    this.host.clearAlert();
    const rigRadio = this.radios('character').find((r) => r.value === 'rig');
    try {
      this.host.announce(`Loading the rig "${file.name}"…`);
      const name = await this.stage.loadRig(file);
      byId('rig-label', HTMLSpanElement).textContent = name;
      if (rigRadio) rigRadio.disabled = false;
      this.setCharacter('rig');
      this.host.announce(`Your rig "${name}" is dancing.`);
    } catch (error) {
      this.host.announce('');
      this.host.showError(describeError(error));
    }
  }

  private setCamera(mode: CameraMode): void {
    for (const radio of this.radios('camera')) radio.checked = radio.value === mode;
    this.stage.setCameraMode(mode);
    this.host.invalidate();
  }

  private setCharacter(choice: CharacterChoice): void {
    for (const radio of this.radios('character')) radio.checked = radio.value === choice;
    this.stage.setCharacter(choice);
    this.host.invalidate();
  }

  private radios(group: 'character' | 'camera'): HTMLInputElement[] {
    return queryAll(document, `input[name="${group}"]`, HTMLInputElement);
  }

  private checked(group: 'character' | 'camera'): string | null {
    return this.radios(group).find((r) => r.checked)?.value ?? null;
  }
}
