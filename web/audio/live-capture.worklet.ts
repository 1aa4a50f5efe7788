// The microphone tap of live mode, on the audio rendering thread: mixes the input to
// mono and hands it to the page in blocks of BLOCK samples (~43 ms at 48 kHz), each with
// the audio frame of its first sample (the live clock). Nothing is kept after a block
// is posted.

// The AudioWorkletGlobalScope names this file uses (TypeScript's DOM lib lacks them).
declare const currentFrame: number;
declare function registerProcessor(name: string, processor: new () => object): void;
declare class AudioWorkletProcessor {
  readonly port: MessagePort;
}

const BLOCK = 2048;

class LiveCaptureProcessor extends AudioWorkletProcessor {
  private block = new Float32Array(BLOCK);
  private filled = 0;
  private blockStartFrame = 0;

  process(inputs: Float32Array[][]): boolean {
    const channels = inputs[0];
    if (!channels || channels.length === 0) return true;
    const n = channels[0].length;
    for (let i = 0; i < n; i++) {
      if (this.filled === 0) this.blockStartFrame = currentFrame + i;
      let sum = 0;
      for (const c of channels) sum += c[i];
      this.block[this.filled++] = sum / channels.length;
      if (this.filled === BLOCK) {
        this.port.postMessage({ samples: this.block, startFrame: this.blockStartFrame }, [this.block.buffer]);
        this.block = new Float32Array(BLOCK);
        this.filled = 0;
      }
    }
    return true;
  }
}

registerProcessor('live-capture', LiveCaptureProcessor);
