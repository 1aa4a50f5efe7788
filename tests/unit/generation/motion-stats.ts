// Measures of generated motion shared by the generation tests.

/** Mean joint speed between frames t−1 and t (metres per frame), for t ≥ 1; speeds[0] = 0. */
export function jointSpeeds(positions: Float32Array, frames: number, joints: number): Float64Array {
  const speeds = new Float64Array(frames);
  for (let t = 1; t < frames; t++) {
    let sum = 0;
    for (let j = 0; j < joints; j++) {
      const a = ((t - 1) * joints + j) * 3;
      const b = (t * joints + j) * 3;
      sum += Math.hypot(positions[b] - positions[a], positions[b + 1] - positions[a + 1], positions[b + 2] - positions[a + 2]);
    }
    speeds[t] = sum / joints;
  }
  return speeds;
}
