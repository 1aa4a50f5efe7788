// The motion that generation hands to the character, the exporters and the UI.
// Data only: no three.js here, so Node (CLI) and the browser share it.

/** Seconds on the song's own clock (0 = the first sample of the song). */
export type Seconds = number;

export interface SkeletonDefinition {
  /** Joint names in model order (see docs/ARCHITECTURE.md "Canonical skeleton"). */
  readonly jointNames: readonly string[];
  /** Parent joint index per joint, -1 for the root. */
  readonly parents: readonly number[];
  /** Bone b goes from parents[boneChildren[b]] to boneChildren[b]. */
  readonly boneChildren: readonly number[];
  /** Length of bone b in metres (the training data's mean). */
  readonly boneLengthsMetres: readonly number[];
}

/**
 * A generated dance: world-space joint positions at a fixed frame rate.
 * `positions` is (frameCount × joints × 3), metres, Y up, root path included.
 * Frames may still be arriving while the song plays: `frameCount` grows as
 * generation streams, and `complete` turns true when the whole song is done.
 */
export interface DanceMotion {
  readonly skeleton: SkeletonDefinition;
  readonly fps: number;
  positions: Float32Array;
  frameCount: number;
  complete: boolean;
  /** Beat times of the song, seconds. */
  readonly beatTimesSeconds: Float32Array;
  /** Total length the dance will have when complete, seconds. */
  readonly durationSeconds: Seconds;
  /**
   * Height of the floor the dancer stands on, metres: 0 for the engine's dances (every
   * frame grounded, motion/grounding.ts). Absent: the character finds it in the frames.
   */
  readonly floorY?: number;
}
