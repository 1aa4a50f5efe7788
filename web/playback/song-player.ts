// Plays a decoded song through Web Audio and keeps a PlaybackClock in step with it:
// every start, pause and seek schedules the audio and moves the clock at the same
// AudioContext instant, so the pose computed from the clock matches what is heard.
import type { Seconds } from '../motion/types.ts';
import { PlaybackClock } from './clock.ts';

export class SongPlayer {
  readonly clock: PlaybackClock;
  private readonly context: BaseAudioContext;
  private readonly buffer: AudioBuffer;
  private readonly output: GainNode;
  private source: AudioBufferSourceNode | null = null;

  /** `context`: the page's AudioContext, or an OfflineAudioContext (tests step its time with suspend()). */
  constructor(context: BaseAudioContext, buffer: AudioBuffer) {
    this.context = context;
    this.buffer = buffer;
    this.clock = new PlaybackClock(context, { durationSeconds: buffer.duration });
    this.output = context.createGain();
    this.output.connect(context.destination);
  }

  get playing(): boolean {
    return this.clock.playing;
  }

  /** Starts (or resumes) playback where the clock stands. */
  async play(): Promise<void> {
    // A realtime context may start suspended (autoplay policy); an offline one is driven by its owner.
    if (this.context.state === 'suspended' && 'close' in this.context) await (this.context as AudioContext).resume();
    if (this.clock.playing) return;
    const now = this.context.currentTime;
    this.clock.play(now);
    this.startSource(now);
  }

  pause(): void {
    this.stopSource();
    this.clock.pause();
  }

  seek(timeSeconds: Seconds): void {
    const wasPlaying = this.clock.playing;
    this.stopSource();
    const now = this.context.currentTime;
    this.clock.seek(timeSeconds, now);
    if (wasPlaying) this.startSource(now);
  }

  dispose(): void {
    this.stopSource();
    this.clock.pause();
    this.output.disconnect();
  }

  private startSource(atContextTime: number): void {
    const node = this.context.createBufferSource();
    node.buffer = this.buffer;
    node.connect(this.output);
    node.onended = () => {
      if (this.source === node) {
        this.source = null;
        if (this.clock.ended) this.clock.pause();
      }
    };
    // The clock was (re)started at this context instant; the audio starts at the same one.
    node.start(atContextTime, this.clock.scheduleOffsetSeconds);
    this.source = node;
  }

  private stopSource(): void {
    const node = this.source;
    if (!node) return;
    this.source = null;
    node.onended = null;
    node.stop();
    node.disconnect();
  }
}
