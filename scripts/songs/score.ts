// Composition: turns a song description and its beat grid into a list of notes.
// Drums sit exactly on the grid (the beat ground truth); bass, chords and a plucked
// arpeggio follow a diatonic progression, one chord per bar. All choices that vary
// (velocities, arpeggio tones) come from the seeded generator.

import { mixSeed, mulberry32 } from './prng.ts';
import type { BeatGrid } from './tempo-map.ts';

export type Instrument = 'kick' | 'snare' | 'hat' | 'openHat' | 'bass' | 'chord' | 'arp';

export const DRUM_INSTRUMENTS: readonly Instrument[] = ['kick', 'snare', 'hat', 'openHat'];

export interface Note {
  instrument: Instrument;
  /** Onset, seconds (exact; drums fall on beat times or exact fractions of a beat). */
  timeSeconds: number;
  durationSeconds: number;
  /** MIDI note number; the kick's tuning; 0 for the other drums. */
  midi: number;
  /** 0..1 */
  velocity: number;
  /** Seed of this note's own noise and phase stream. */
  seed: number;
}

/**
 * `groove`: kick on every beat, snare on the even beats, closed hats on the beat and open
 * hats on the off-beat, 8th-note bass, a pad per bar plus off-beat stabs.
 * `waltz`: kick on the downbeat, bass on 1 (root and fifth by turns), chord stabs on the
 * other beats ("oom-pah-pah"), hats on every beat, a soft snare on the last beat.
 */
export type SongStyle = 'groove' | 'waltz';

export interface Key {
  /** MIDI note of the tonic, for example 57 = A3. */
  tonicMidi: number;
  mode: 'major' | 'minor';
}

const SCALE_STEPS: Record<Key['mode'], readonly number[]> = {
  major: [0, 2, 4, 5, 7, 9, 11],
  minor: [0, 2, 3, 5, 7, 8, 10],
};

/** MIDI notes of the diatonic triad on scale degree 1..7, root first. */
export function triad(key: Key, degree: number): [number, number, number] {
  if (!Number.isInteger(degree) || degree < 1 || degree > 7) {
    throw new Error(`chord degree must be an integer 1..7 (1 = tonic), got ${degree}`);
  }
  const steps = SCALE_STEPS[key.mode];
  const note = (scaleIndex: number): number =>
    key.tonicMidi + steps[scaleIndex % 7] + 12 * Math.floor(scaleIndex / 7);
  const root = degree - 1;
  return [note(root), note(root + 2), note(root + 4)];
}

export interface ScoreOptions {
  style: SongStyle;
  key: Key;
  /** Scale degrees, one chord per bar, cycled. */
  progression: readonly number[];
  seed: number;
  durationSeconds: number;
}

/** Brings a note into [low, low + 12). */
function intoOctave(midi: number, low: number): number {
  return low + ((((midi - low) % 12) + 12) % 12);
}

export function composeScore(grid: BeatGrid, options: ScoreOptions): Note[] {
  if (options.progression.length === 0) throw new Error('progression is empty: give scale degrees such as [1, 5, 6, 4]');
  const random = mulberry32(options.seed);
  const notes: Note[] = [];
  const add = (instrument: Instrument, timeSeconds: number, durationSeconds: number, midi: number, velocity: number): void => {
    if (timeSeconds >= options.durationSeconds) return;
    const humanized = Math.min(1, velocity * (0.9 + 0.2 * random()));
    notes.push({ instrument, timeSeconds, durationSeconds, midi, velocity: humanized, seed: mixSeed(options.seed, notes.length) });
  };
  const beats = grid.beatTimesSeconds;
  let bar = -1;
  for (let b = 0; b < beats.length; b++) {
    const t = beats[b];
    const position = grid.beatInBar[b];
    const period = 60 / grid.beatBpm[b];
    if (position === 0) bar++;
    const beatsPerBar = grid.segments.reduce((n, s) => (t >= s.startSeconds ? s.beatsPerBar : n), 4);
    const chord = triad(options.key, options.progression[bar % options.progression.length]);
    const bassRoot = intoOctave(chord[0], 33); // A1..G#2
    const chordVoicing = chord.map((m) => intoOctave(m, 55)); // G3..F#4
    const kickTuning = intoOctave(options.key.tonicMidi, 30); // F#1..F2, 46..87 Hz
    if (options.style === 'groove') {
      add('kick', t, 0, kickTuning, position === 0 ? 1 : 0.9);
      if (position % 2 === 1) add('snare', t, 0, 0, 0.85);
      add('hat', t, 0, 0, 0.45);
      add('openHat', t + period / 2, 0, 0, 0.55);
      const walk = [bassRoot, bassRoot, bassRoot + 7, bassRoot + 12][position % 4];
      add('bass', t, 0.45 * period, walk, 0.9);
      add('bass', t + period / 2, 0.3 * period, bassRoot + 12, 0.55);
      if (position === 0) for (const m of chordVoicing) add('chord', t, beatsPerBar * period * 0.95, m, 0.45);
      if (position % 2 === 1) for (const m of chordVoicing) add('chord', t + period / 2, 0.3 * period, m + 12, 0.5);
      if (bar >= 2) {
        for (let half = 0; half < 2; half++) {
          if (random() < 0.75) {
            const tone = chordVoicing[Math.floor(random() * 3)] + 12 * (1 + Math.floor(random() * 2));
            add('arp', t + (half * period) / 2, period / 2, tone, 0.6);
          }
        }
      }
    } else {
      if (position === 0) {
        add('kick', t, 0, kickTuning, 1);
        add('bass', t, 0.9 * period, bar % 2 === 0 ? bassRoot : bassRoot + 7, 1);
      } else {
        for (const m of chordVoicing) add('chord', t, 0.45 * period, m, 0.75);
      }
      add('hat', t, 0, 0, position === 0 ? 0.5 : 0.35);
      if (position === beatsPerBar - 1) add('snare', t, 0, 0, 0.35);
      if (bar >= 1 && random() < 0.8) {
        const tone = chordVoicing[Math.floor(random() * 3)] + 12;
        add('arp', t, 0.9 * period, tone, position === 0 ? 0.75 : 0.55);
      }
    }
  }
  return notes;
}
