// An editable dance generated on a tempo-warped grid (tempo-warp.ts) and read back at the
// song's own frames. To everything outside (the worker, the CLI, the app's editor, edits
// files and links) it is a dance on the song's 10 fps grid: beat frames, frame ranges
// and motion are real; inside, an EditableDance runs on the warped features and beats, and
// each stretch of warped frames it finishes is read back into the real motion
// (unwarpFrames: bones keep their lengths, feet stay on the floor).
//
// Feet in contact are held again on the real grid (motion/grounding.ts's hold, step by
// step on the read-back frames): held on the warped grid only, a planted foot's small
// creep there is multiplied by the rate r (contact sliding on val 0.08 → 0.14 m/s, the
// data's 0.11; with the second hold 0.06). The hold's horizontal shift is summed along the
// dance. An edited stretch (frames that differ from the unedited dance) gets the
// unedited dance's sum plus the sum of its own change, bent back to the unedited sum by
// the frame after it, so every frame after an edit stays bit-identical, and the result
// depends only on the unedited dance and the edited frames: edits one at a time and all
// at once (a link, the CLI) give the same dance.
import type { DanceMotion } from '../motion/types.ts';
import { footPointIndices, stanceStep } from '../motion/grounding.ts';
import type { WindowResult } from './engine.ts';
import { checkEdits, ownerWindow, type BeatEdit, type DanceEdits } from './edits.ts';
import type { BeatAlternatives, EditableDance, FrameRange } from './edited-dance.ts';
import { realFramesDone, realRangeOf, unwarpFrames, type TempoWarp, type WarpSkeleton } from './tempo-warp.ts';
import type { WindowGeometry } from './window.ts';

/** What the worker, the engine and the CLI use of a dance that can be edited. */
export type DanceEditing = Pick<EditableDance, 'motion' | 'seed' | 'windowCount' | 'editableBeatFrames' | 'currentEdits' | 'check' | 'generate' | 'setEdits' | 'alternatives'>;

export class TempoWarpedDance implements DanceEditing {
  readonly editableBeatFrames: ReadonlySet<number>;
  private readonly toWarped = new Map<number, number>();
  private readonly toReal = new Map<number, number>();
  private edits: DanceEdits = [];
  private readonly sk: WarpSkeleton;
  private readonly J3: number;
  private readonly rootJoint: number;
  /** The read-back frames before the real-grid hold: the unedited dance's, and now. */
  private readonly baseRaw: Float32Array;
  private readonly raw: Float32Array;
  /** The hold's summed horizontal shift (x, z) at every real frame: unedited, and now. */
  private readonly baseHeld: Float64Array;
  private readonly held: Float64Array;

  /**
   * `inner` generates into `inner.motion` (the warped grid); `realBeats` and `warpedBeats`
   * are the song's beat frames on each grid, in the same order (one per beat).
   */
  constructor(
    private readonly inner: EditableDance,
    readonly motion: DanceMotion,
    private readonly warp: TempoWarp,
    realBeats: Int32Array,
    warpedBeats: Int32Array,
    private readonly g: WindowGeometry,
    private readonly poseValues: number,
  ) {
    if (realBeats.length !== warpedBeats.length) throw new Error('TempoWarpedDance: a beat fell on another after the warp');
    for (let i = 0; i < realBeats.length; i++) {
      this.toWarped.set(realBeats[i], warpedBeats[i]);
      this.toReal.set(warpedBeats[i], realBeats[i]);
    }
    const editable = new Set<number>();
    for (const f of inner.editableBeatFrames) {
      const real = this.toReal.get(f);
      if (real !== undefined) editable.add(real);
    }
    this.editableBeatFrames = editable;
    const s = motion.skeleton;
    this.sk = { parents: s.parents, boneChildren: s.boneChildren, boneLengthsMetres: s.boneLengthsMetres, feet: footPointIndices(s) };
    this.J3 = s.parents.length * 3;
    this.rootJoint = s.parents.indexOf(-1);
    this.baseRaw = new Float32Array(motion.positions.length);
    this.raw = new Float32Array(motion.positions.length);
    this.baseHeld = new Float64Array(2 * warp.realFrames);
    this.held = new Float64Array(2 * warp.realFrames);
  }

  get seed(): number {
    return this.inner.seed;
  }

  get windowCount(): number {
    return this.inner.windowCount;
  }

  get currentEdits(): DanceEdits {
    return this.edits;
  }

  /** Edits on the song's grid (a file, a link, the editor), checked against its beats. */
  check(edits: unknown, where?: string): DanceEdits {
    return checkEdits(edits, this.editableBeatFrames, this.g, this.poseValues, where);
  }

  private warped(edits: DanceEdits): DanceEdits {
    return edits.map((e): BeatEdit => {
      const f = this.toWarped.get(e.beatFrame);
      if (f === undefined) throw new Error(`edit at frame ${e.beatFrame}: the song has no beat there`);
      return { ...e, beatFrame: f, window: ownerWindow(f, this.g) };
    });
  }

  /** The hold's correction of step f − 1 → f (f ≥ 1) on read-back frames `p`, their own root step. */
  private stepCorrection(p: Float32Array, f: number): [number, number] {
    const a = (f - 1) * this.J3;
    const b = f * this.J3;
    const r = this.rootJoint * 3;
    return stanceStep(p, a, b, this.rootJoint, this.sk.feet, p[b + r] - p[a + r], p[b + r + 2] - p[a + r + 2], this.motion.fps);
  }

  /** Real frames [from, to) = read-back frames shifted by the hold. */
  private writeFrames(from: number, to: number): void {
    const out = this.motion.positions;
    for (let f = from; f < to; f++) {
      const x = this.held[2 * f];
      const z = this.held[2 * f + 1];
      for (let i = f * this.J3; i < (f + 1) * this.J3; i += 3) {
        out[i] = this.raw[i] + x;
        out[i + 1] = this.raw[i + 1];
        out[i + 2] = this.raw[i + 2] + z;
      }
    }
  }

  /** The unedited dance, frames [from, to) read back, held and written. */
  private base(from: number, to: number): void {
    unwarpFrames(this.inner.motion.positions, this.baseRaw, this.sk, this.warp, from, to);
    this.raw.set(this.baseRaw.subarray(from * this.J3, to * this.J3), from * this.J3);
    for (let f = Math.max(from, 1); f < to; f++) {
      const [cx, cz] = this.stepCorrection(this.baseRaw, f);
      this.baseHeld[2 * f] = this.baseHeld[2 * f - 2] + cx;
      this.baseHeld[2 * f + 1] = this.baseHeld[2 * f - 1] + cz;
    }
    this.held.set(this.baseHeld.subarray(2 * from, 2 * to), 2 * from);
    this.writeFrames(from, to);
  }

  async *generate(edits: DanceEdits = [], signal?: AbortSignal): AsyncGenerator<WindowResult> {
    // With edits, the unedited dance first, then the edits on it (as setEdits): frames
    // before the first edited window are final as they come, the rest at the end.
    const warpedEdits = this.warped(edits);
    const firstEdited = warpedEdits.length === 0 ? Number.POSITIVE_INFINITY
      : Math.min(...warpedEdits.map((e) => (e.window === 0 ? 0 : e.window * this.g.hopFrames + this.g.seedFrames)));
    const bound = Number.isFinite(firstEdited) ? realFramesDone(this.warp, firstEdited) : this.warp.realFrames;
    let read = 0;
    let shown = 0;
    let last: WindowResult | null = null;
    for await (const w of this.inner.generate([], signal)) {
      last = w;
      const upTo = w.index === w.windowCount - 1 ? this.warp.realFrames : realFramesDone(this.warp, w.startFrame + w.frameCount);
      this.base(read, upTo);
      read = upTo;
      const until = Math.min(upTo, bound);
      if (until > shown || (until === this.warp.realFrames && !this.motion.complete)) {
        yield this.result(w, shown, until);
        shown = until;
      }
    }
    if (warpedEdits.length > 0 && last) {
      await this.setEdits(edits);
      yield this.result(last, shown, this.warp.realFrames);
    }
    this.edits = edits;
  }

  private result(w: WindowResult, startFrame: number, end: number): WindowResult {
    this.motion.frameCount = end;
    this.motion.complete = end === this.warp.realFrames;
    return { ...w, index: this.motion.complete ? w.windowCount - 1 : w.index, startFrame, frameCount: end - startFrame, positions: this.motion.positions.subarray(startFrame * this.J3, end * this.J3) };
  }

  private differs(f: number): boolean {
    for (let i = f * this.J3; i < (f + 1) * this.J3; i++) if (this.raw[i] !== this.baseRaw[i]) return true;
    return false;
  }

  /** An edited stretch [a, e): the unedited sum plus its own change, bent back by frame e. */
  private holdEdited(a: number, e: number): void {
    const T = this.warp.realFrames;
    let sx = 0;
    let sz = 0;
    for (let f = Math.max(a, 1); f <= Math.min(e, T - 1); f++) {
      const [cx, cz] = this.stepCorrection(this.raw, f);
      const [bx, bz] = this.stepCorrection(this.baseRaw, f);
      sx += cx - bx;
      sz += cz - bz;
      if (f < e) {
        this.held[2 * f] = this.baseHeld[2 * f] + sx;
        this.held[2 * f + 1] = this.baseHeld[2 * f + 1] + sz;
      }
    }
    if (a === 0) {
      this.held[0] = this.baseHeld[0];
      this.held[1] = this.baseHeld[1];
    }
    if (e < T) {
      const span = e + 1 - a;
      for (let f = a; f < e; f++) {
        const u = (f - a + 1) / span;
        const s = u * u * (3 - 2 * u);
        this.held[2 * f] -= sx * s;
        this.held[2 * f + 1] -= sz * s;
      }
    }
    this.writeFrames(a, e);
  }

  async setEdits(edits: DanceEdits): Promise<FrameRange[]> {
    const ranges = await this.inner.setEdits(this.warped(edits));
    this.edits = edits;
    const T = this.warp.realFrames;
    const touched = new Uint8Array(T);
    for (const r of ranges) {
      const { startFrame: a, frameCount } = realRangeOf(this.warp, r.startFrame, r.startFrame + r.frameCount);
      unwarpFrames(this.inner.motion.positions, this.raw, this.sk, this.warp, a, a + frameCount);
      touched.fill(1, a, a + frameCount);
    }
    // Every stretch of frames that differ from the unedited dance and meets a touched
    // frame is held again as a whole; touched frames equal to it get its values back.
    const out: FrameRange[] = [];
    for (let f = 0; f < T; ) {
      if (!this.differs(f)) {
        if (touched[f]) {
          this.held[2 * f] = this.baseHeld[2 * f];
          this.held[2 * f + 1] = this.baseHeld[2 * f + 1];
          this.writeFrames(f, f + 1);
          out.push({ startFrame: f, frameCount: 1 });
        }
        f++;
        continue;
      }
      let e = f;
      let meets = false;
      while (e < T && this.differs(e)) {
        if (touched[e]) meets = true;
        e++;
      }
      if (meets || (e < T && touched[e])) {
        this.holdEdited(f, e);
        out.push({ startFrame: f, frameCount: e - f });
      }
      f = e;
    }
    // Adjacent ranges merged, in order.
    const merged: FrameRange[] = [];
    for (const r of out) {
      const prev = merged[merged.length - 1];
      if (prev && prev.startFrame + prev.frameCount === r.startFrame) merged[merged.length - 1] = { startFrame: prev.startFrame, frameCount: prev.frameCount + r.frameCount };
      else merged.push(r);
    }
    return merged;
  }

  async alternatives(beatFrame: number, drawSeeds: readonly number[]): Promise<BeatAlternatives> {
    const f = this.toWarped.get(beatFrame);
    if (f === undefined || !this.editableBeatFrames.has(beatFrame)) throw new Error(`frame ${beatFrame} holds no editable beat`);
    const alt = await this.inner.alternatives(f, drawSeeds);
    return { ...alt, beatFrame, window: ownerWindow(beatFrame, this.g) };
  }
}
