// The dance as JSON (`npm run dance -- … --format json`): fps, joint names, parents
// (-1 for the root), positions (frames × joints × [x, y, z], metres, Y up, world space
// with the root path) and the song's beats (seconds).
import type { DanceMotion } from './types.ts';

export interface DanceJson {
  readonly format: 'danceanyway-motion';
  readonly version: 1;
  readonly fps: number;
  readonly durationSeconds: number;
  readonly frameCount: number;
  readonly joints: string[];
  readonly parents: number[];
  readonly positions: number[][][];
  readonly beats: number[];
}

/** Rounds to 0.01 mm: far below what a viewer sees, a third of the file of full floats. */
const round5 = (v: number): number => Math.round(v * 1e5) / 1e5;

export function toDanceJson(motion: DanceMotion): DanceJson {
  const J = motion.skeleton.parents.length;
  const positions: number[][][] = [];
  for (let f = 0; f < motion.frameCount; f++) {
    const frame: number[][] = [];
    for (let j = 0; j < J; j++) {
      const o = (f * J + j) * 3;
      frame.push([round5(motion.positions[o]), round5(motion.positions[o + 1]), round5(motion.positions[o + 2])]);
    }
    positions.push(frame);
  }
  return {
    format: 'danceanyway-motion',
    version: 1,
    fps: motion.fps,
    durationSeconds: motion.durationSeconds,
    frameCount: motion.frameCount,
    joints: [...motion.skeleton.jointNames],
    parents: [...motion.skeleton.parents],
    positions,
    beats: Array.from(motion.beatTimesSeconds, (t) => Math.round(t * 1e4) / 1e4),
  };
}

export function writeDanceJson(motion: DanceMotion): string {
  return JSON.stringify(toDanceJson(motion));
}
