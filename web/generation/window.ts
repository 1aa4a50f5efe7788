// Pure helpers of whole-song windowing (METHOD.md "Generating a whole song"): which
// frames a window covers, which beats it holds, and the network inputs built from them.
// The Python reference (bench/reference_generate.py) mirrors each function.

export interface WindowGeometry {
  /** T: frames per window (70). */
  readonly windowFrames: number;
  /** T_S: seed frames at the start of each window (20). */
  readonly seedFrames: number;
  /** Frames between window starts (50 = T − T_S). */
  readonly hopFrames: number;
  /** |B|: beat tokens per window (20). */
  readonly maxBeats: number;
}

/** Windows needed to cover `totalFrames`: window k covers [hop·k, hop·k + T). */
export function windowCount(totalFrames: number, g: WindowGeometry): number {
  if (totalFrames <= g.windowFrames) return 1;
  return Math.ceil((totalFrames - g.windowFrames) / g.hopFrames) + 1;
}

/**
 * Beat times → sorted, distinct frames on the motion grid: frame = round(fps · t),
 * rounding halves up (Math.round; the Python reference uses floor(x + 0.5) to match).
 * Beats outside [0, totalFrames) are dropped.
 */
export function beatFramesOf(beatTimesSeconds: ArrayLike<number>, fps: number, totalFrames: number): Int32Array {
  const frames: number[] = [];
  for (let i = 0; i < beatTimesSeconds.length; i++) {
    const t = beatTimesSeconds[i];
    if (!Number.isFinite(t)) continue;
    const f = Math.round(fps * t);
    if (f >= 0 && f < totalFrames) frames.push(f);
  }
  frames.sort((a, b) => a - b);
  return Int32Array.from(frames.filter((f, i) => i === 0 || f !== frames[i - 1]));
}

/**
 * The beat frames of the window starting at `start`, as frame indices inside it.
 * More beats than tokens (over 20 in 7 s, i.e. above ~170 BPM) keeps every
 * ceil(n / maxBeats)-th beat, starting with the first: every other beat up to 40 beats.
 */
export function beatsInWindow(beatFrames: Int32Array, start: number, g: WindowGeometry): number[] {
  const inside: number[] = [];
  for (let i = 0; i < beatFrames.length; i++) {
    const f = beatFrames[i] - start;
    if (f >= 0 && f < g.windowFrames) inside.push(f);
  }
  return thinBeats(inside, g.maxBeats);
}

/** At most `cap` of a window's sorted beats: every ceil(n / cap)-th, starting with the first. */
export function thinBeats(beats: readonly number[], cap: number): number[] {
  if (beats.length <= cap) return beats.slice();
  const stride = Math.ceil(beats.length / cap);
  return beats.filter((_, i) => i % stride === 0);
}

/**
 * The BPS tokens' key frames of a window from all its beats (window-relative, sorted): the
 * beats thinned to what the tokens hold (`beatCapOf`), then subdivided (`keyFrames`). The
 * whole-song runner and live mode both go through it. Python: eval/generate.py window_keys.
 */
export function windowKeyFrames(beats: readonly number[], maxBeats: number, subdivision: 1 | 2): number[] {
  return keyFrames(thinBeats(beats, beatCapOf(maxBeats, subdivision)), subdivision);
}

/**
 * The frames the networks put key poses at, from a window's beats (sorted): the beats
 * themselves, and with `subdivision` 2 also ⌊(a + b) / 2⌋ between each two beats a, b that
 * have a frame between them. Python: eval/generate.py `key_frames`.
 */
export function keyFrames(beats: readonly number[], subdivision: 1 | 2): number[] {
  if (subdivision === 1) return beats.slice();
  const keys: number[] = [];
  beats.forEach((b, i) => {
    if (i > 0 && b - beats[i - 1] >= 2) keys.push(Math.floor((beats[i - 1] + b) / 2));
    keys.push(b);
  });
  return keys;
}

/** Beats a window may hold so that its key frames fit the BPS tokens: ⌈maxBeats / subdivision⌉. */
export function beatCapOf(maxBeats: number, subdivision: 1 | 2): number {
  return Math.ceil(maxBeats / subdivision);
}

/**
 * Copies song features rows [start, start + T) into `out` (T × D); rows past the song's
 * end get `silenceRow` (D), so the last window is padded with silence.
 */
export function fillWindowAudio(
  features: Float32Array,
  totalFrames: number,
  start: number,
  silenceRow: Float32Array,
  g: WindowGeometry,
  out: Float32Array,
): void {
  const D = silenceRow.length;
  for (let t = 0; t < g.windowFrames; t++) {
    const f = start + t;
    if (f < totalFrames) out.set(features.subarray(f * D, (f + 1) * D), t * D);
    else out.set(silenceRow, t * D);
  }
}

/** BPS beat tokens: frames (int64, padding 0), real-beat mask, seed-beat mask (frame < T_S). */
export function fillBeatTokens(
  beats: readonly number[],
  g: WindowGeometry,
  frames: BigInt64Array,
  beatMask: Float32Array,
  seedBeatMask: Float32Array,
): void {
  frames.fill(0n);
  beatMask.fill(0);
  seedBeatMask.fill(0);
  beats.forEach((f, i) => {
    frames[i] = BigInt(f);
    beatMask[i] = 1;
    if (f < g.seedFrames) seedBeatMask[i] = 1;
  });
}

/**
 * RPS input X (T × bones × 3) and mask m (T): the seed at frames 0..T_S−1, the BPS pose
 * of each beat at frames ≥ T_S, zeros elsewhere; m is 1 exactly where X holds a pose.
 * With `keyStride` k > 1 (spec.json keyStride) only every k-th of the beats at or after
 * the seed is given, from the first (eval/generate.py run_window), and the frames in
 * `always` (a person's edited beats) whatever their place.
 */
export function fillRepletionInput(
  seedPoses: Float32Array,
  beats: readonly number[],
  beatPoses: Float32Array,
  boneCount: number,
  g: WindowGeometry,
  poses: Float32Array,
  mask: Float32Array,
  keyStride = 1,
  always: readonly number[] = [],
): void {
  const P = boneCount * 3;
  poses.fill(0);
  mask.fill(0);
  poses.set(seedPoses.subarray(0, g.seedFrames * P), 0);
  mask.fill(1, 0, g.seedFrames);
  let rank = 0;
  beats.forEach((f, i) => {
    if (f < g.seedFrames) return;
    const given = rank++ % keyStride === 0 || always.includes(f);
    if (!given) return;
    poses.set(beatPoses.subarray(i * P, (i + 1) * P), f * P);
    mask[f] = 1;
  });
}

/**
 * Normalizes every bone vector of `poses` (frames × bones × 3) in place. A vector the
 * network left at zero length (never seen with the shipped models) takes `fallback`'s.
 */
export function normalizeBones(poses: Float32Array, fallback: Float32Array): void {
  for (let i = 0; i < poses.length; i += 3) {
    const n = Math.hypot(poses[i], poses[i + 1], poses[i + 2]);
    if (n > 1e-8 && Number.isFinite(n)) {
      poses[i] /= n;
      poses[i + 1] /= n;
      poses[i + 2] /= n;
    } else {
      poses[i] = fallback[i % fallback.length];
      poses[i + 1] = fallback[(i + 1) % fallback.length];
      poses[i + 2] = fallback[(i + 2) % fallback.length];
    }
  }
}

/**
 * Bends RPS's output `poses` (T × bones × 3, normalized) so that at each frame of `pins`
 * it is exactly the key pose given there (`keyPoses`, one per frame of `keys`): each frame
 * between the key frames either side of a pin (5 frames where there is none) is blended
 * toward the pinned pose with a raised-cosine weight, 1 at the pin and 0 at those key
 * frames, which keep what RPS made of them; only frames [from, to) change, and each
 * changed bone is normalized again. Blending toward the pose (not adding the gap at the
 * pin) also takes out any jump RPS makes into it: an edited beat just after a window's
 * seed is reached over the frames before it. Pins that are not key frames, lie outside
 * [from, to) or at frame 0 are ignored.
 */
export function pinKeyPoses(
  poses: Float32Array,
  keys: readonly number[],
  keyPoses: Float32Array,
  pins: readonly number[],
  boneCount: number,
  from: number,
  to: number,
): void {
  const P = boneCount * 3;
  for (const f of pins) {
    const i = keys.indexOf(f);
    if (i < 0 || f < Math.max(1, from) || f >= to) continue;
    const key = keyPoses.subarray(i * P, (i + 1) * P);
    const before = i > 0 ? Math.max(1, f - keys[i - 1]) : PIN_REACH_FRAMES;
    const after = i + 1 < keys.length ? Math.max(1, keys[i + 1] - f) : PIN_REACH_FRAMES;
    for (let t = Math.max(from, f - before + 1); t < Math.min(to, f + after); t++) {
      const w = 0.5 * (1 + Math.cos((Math.PI * Math.abs(t - f)) / (t < f ? before : after)));
      const frame = poses.subarray(t * P, (t + 1) * P);
      const own = frame.slice();
      for (let j = 0; j < P; j++) frame[j] += w * (key[j] - frame[j]);
      normalizeBones(frame, w < 0.5 ? own : key);
    }
  }
}

/** How far a pinned key pose reaches on a side with no other key frame. */
export const PIN_REACH_FRAMES = 5;
