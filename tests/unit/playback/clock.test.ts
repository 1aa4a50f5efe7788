import { describe, expect, test } from 'vitest';
import { PlaybackClock, type AudioTimeSource } from '../../../web/playback/clock.ts';

/** The time source under test's control: the same shape as an AudioContext. */
class ManualAudioTime implements AudioTimeSource {
  currentTime = 0;
  outputLatency = 0;
  baseLatency = 0;
  advance(seconds: number): void {
    this.currentTime += seconds;
  }
}

describe('PlaybackClock', () => {
  test('song time follows the audio clock, not the number of frames drawn', () => {
    const audio = new ManualAudioTime();
    audio.currentTime = 12.5; // the context has been running before the song starts
    const clock = new PlaybackClock(audio);
    expect(clock.timeSeconds).toBe(0);
    clock.play();
    // Uneven "frames": the clock reads the time source, whatever the frame times were.
    for (const dt of [0.016, 0.033, 0.2, 0.001]) audio.advance(dt);
    expect(clock.timeSeconds).toBeCloseTo(0.25, 12);
    expect(clock.playing).toBe(true);
  });

  test('pause holds the time, resume continues from there', () => {
    const audio = new ManualAudioTime();
    const clock = new PlaybackClock(audio);
    clock.play();
    audio.advance(3);
    clock.pause();
    audio.advance(10);
    expect(clock.timeSeconds).toBeCloseTo(3, 12);
    expect(clock.playing).toBe(false);
    clock.play();
    audio.advance(1.5);
    expect(clock.timeSeconds).toBeCloseTo(4.5, 12);
  });

  test('seek while playing and while paused, clamped to the song', () => {
    const audio = new ManualAudioTime();
    const clock = new PlaybackClock(audio, { durationSeconds: 60 });
    clock.play();
    audio.advance(2);
    clock.seek(40);
    audio.advance(0.5);
    expect(clock.timeSeconds).toBeCloseTo(40.5, 12);
    clock.pause();
    clock.seek(10);
    audio.advance(5);
    expect(clock.timeSeconds).toBeCloseTo(10, 12);
    clock.seek(-3);
    expect(clock.timeSeconds).toBe(0);
    clock.seek(99);
    expect(clock.timeSeconds).toBe(60);
    expect(() => clock.seek(Number.NaN)).toThrow(/finite/);
  });

  test('stops at the end of the song and restarts from 0 on play', () => {
    const audio = new ManualAudioTime();
    const clock = new PlaybackClock(audio, { durationSeconds: 5 });
    clock.play();
    audio.advance(7);
    expect(clock.timeSeconds).toBe(5);
    expect(clock.ended).toBe(true);
    expect(clock.playing).toBe(false);
    clock.pause();
    clock.play();
    audio.advance(1);
    expect(clock.timeSeconds).toBeCloseTo(1, 12);
  });

  test('compensates output latency: the pose matches what is heard', () => {
    const audio = new ManualAudioTime();
    audio.outputLatency = 0.04;
    audio.baseLatency = 0.01;
    const clock = new PlaybackClock(audio);
    clock.seek(20);
    clock.play();
    audio.advance(0.02); // nothing audible yet: hold the start
    expect(clock.timeSeconds).toBe(20);
    audio.advance(1);
    expect(clock.timeSeconds).toBeCloseTo(20.97, 12);
    expect(clock.scheduleOffsetSeconds).toBeCloseTo(21.02, 12);
    const raw = new PlaybackClock(audio, { compensateLatency: false });
    raw.play();
    audio.advance(1);
    expect(raw.timeSeconds).toBeCloseTo(1, 12);
  });
});
