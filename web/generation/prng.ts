// The seeded noise source of generation: the same seed gives the same dance on every
// machine. mulberry32 (32-bit state, integer-only steps) is chosen because it is exactly
// reproducible in any language with 32-bit integer maths; the Python reference
// (bench/reference_generate.py) implements the same two functions bit for bit.

/** Uniform numbers in [0, 1) from a 32-bit seed (mulberry32). */
export class Mulberry32 {
  private state: number;

  constructor(seed: number) {
    if (!Number.isInteger(seed)) throw new Error(`PRNG seed must be an integer, got ${seed}`);
    this.state = seed >>> 0;
  }

  /** The 32-bit state: `new Mulberry32(0).resume(s)` continues this stream exactly. */
  get position(): number {
    return this.state;
  }

  resume(state: number): this {
    this.state = state >>> 0;
    return this;
  }

  nextUniform(): number {
    this.state = (this.state + 0x6d2b79f5) >>> 0;
    let t = this.state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  }
}

export interface NoiseSnapshot {
  readonly state: number;
  readonly spare: number;
  readonly hasSpare: boolean;
}

/**
 * Standard normal numbers by Box–Muller, both values of each pair used in order.
 * `fill` writes `out.length` values, continuing the stream across calls.
 */
export class GaussianNoise {
  private readonly uniform: Mulberry32;
  private spare = 0;
  private hasSpare = false;

  constructor(seed: number) {
    this.uniform = new Mulberry32(seed);
  }

  /** Where the stream is, to replay a window's noise later without keeping it. */
  snapshot(): NoiseSnapshot {
    return { state: this.uniform.position, spare: this.spare, hasSpare: this.hasSpare };
  }

  static resume(at: NoiseSnapshot): GaussianNoise {
    const noise = new GaussianNoise(0);
    noise.uniform.resume(at.state);
    noise.spare = at.spare;
    noise.hasSpare = at.hasSpare;
    return noise;
  }

  next(): number {
    if (this.hasSpare) {
      this.hasSpare = false;
      return this.spare;
    }
    // 1 − u lies in (0, 1], so the logarithm is finite.
    const radius = Math.sqrt(-2 * Math.log(1 - this.uniform.nextUniform()));
    const angle = 2 * Math.PI * this.uniform.nextUniform();
    this.spare = radius * Math.sin(angle);
    this.hasSpare = true;
    return radius * Math.cos(angle);
  }

  fill(out: Float32Array): Float32Array {
    for (let i = 0; i < out.length; i++) out[i] = this.next();
    return out;
  }
}
