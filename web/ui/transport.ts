// Play, pause and seek for the app page: one SongPlayer per song (web/playback), made on
// the first Play (browsers start audio only from a user gesture), and the song time it
// keeps while no player exists yet. The Play button shows the state.
import { SongPlayer } from '../playback/song-player.ts';
import { describeError } from './alert.ts';

export interface TransportHost {
  /** The song to play, or null while none is decoded. */
  buffer(): AudioBuffer | null;
  /** Something the view draws changed (time, play state). */
  invalidate(): void;
  showError(message: string): void;
}

export class Transport {
  private audioContext: AudioContext | null = null;
  private player: SongPlayer | null = null;
  /** Song time while no player exists yet (before the first Play). */
  private pausedTimeSeconds = 0;

  constructor(private readonly playButton: HTMLButtonElement, private readonly host: TransportHost) {}

  get playing(): boolean {
    return this.player?.playing ?? false;
  }

  get timeSeconds(): number {
    return this.player ? this.player.clock.timeSeconds : this.pausedTimeSeconds;
  }

  async toggle(): Promise<void> {
    if (this.player?.playing) {
      this.pause();
      return;
    }
    const player = this.ensurePlayer();
    if (!player) return;
    try {
      await player.play();
    } catch (error) {
      this.host.showError(`The browser would not play the song (${describeError(error)}). Click Play again.`);
    }
    this.showPlaying();
  }

  pause(): void {
    this.player?.pause();
    this.showPlaying();
    this.host.invalidate();
  }

  seek(timeSeconds: number): void {
    const duration = this.host.buffer()?.duration ?? 0;
    if (duration <= 0) return;
    const t = Math.min(duration, Math.max(0, timeSeconds));
    if (this.player) this.player.seek(t);
    else this.pausedTimeSeconds = t;
    this.host.invalidate();
  }

  /** Drops the song's player (another song, or none): time back to 0, paused. */
  reset(): void {
    this.player?.dispose();
    this.player = null;
    this.pausedTimeSeconds = 0;
    this.showPlaying();
  }

  /** The button follows a player that stopped by itself (the song ended). */
  followEnd(): void {
    if (!this.playing && this.playButton.getAttribute('aria-pressed') === 'true') this.showPlaying();
  }

  dispose(): void {
    this.reset();
    void this.audioContext?.close();
  }

  private ensurePlayer(): SongPlayer | null {
    const buffer = this.host.buffer();
    if (!buffer) return null;
    if (!this.player) {
      this.audioContext ??= new AudioContext();
      this.player = new SongPlayer(this.audioContext, buffer);
      this.player.seek(this.pausedTimeSeconds);
    }
    return this.player;
  }

  private showPlaying(): void {
    const playing = this.playing;
    this.playButton.setAttribute('aria-pressed', String(playing));
    this.playButton.setAttribute('aria-label', playing ? 'Pause' : 'Play');
  }
}
