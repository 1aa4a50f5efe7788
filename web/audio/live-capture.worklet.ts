// The microphone tap of live mode, on the audio rendering thread: mixes the input to
// mono and posts it in blocks of BLOCK samples (~43 ms at 48 kHz) straight to the
// analysis worker, through the MessagePort the page hands over first (not through the
// page's main thread, which a frame of the 3D view may hold for 200 ms on a slow
// machine). The page gets only the audio frame of the first block's first sample: the
// live clock's zero, the analysis' first sample. Nothing is kept after a block is posted.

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
  private samplesTo: MessagePort | null = null;
  private announced = false;

  constructor() {
    super();
    this.port.onmessage = (event: MessageEvent<{ samplesTo?: MessagePort }>) => {
      if (event.data.samplesTo) this.samplesTo = event.data.samplesTo;
    };
  }

  process(inputs: Float32Array[][]): boolean {
    const channels = inputs[0];
    // Nothing is taken before the analysis' port is here: its first sample is the clock's zero.
    if (!channels || channels.length === 0 || !this.samplesTo) return true;
    const n = channels[0].length;
    for (let i = 0; i < n; i++) {
      if (this.filled === 0) this.blockStartFrame = currentFrame + i;
      let sum = 0;
      for (const c of channels) sum += c[i];
      this.block[this.filled++] = sum / channels.length;
      if (this.filled === BLOCK) {
        if (!this.announced) {
          this.port.postMessage({ startFrame: this.blockStartFrame });
          this.announced = true;
        }
        this.samplesTo.postMessage(this.block, [this.block.buffer]);
        this.block = new Float32Array(BLOCK);
        this.filled = 0;
      }
    }
    return true;
  }
}

registerProcessor('live-capture', LiveCaptureProcessor);
