// Where an edit's windows fall on the song's frames when the shipped spec has a tempo warp
// (web/generation/tempo-warp.ts): the engine's windows are on the warped grid, so window k's
// kept frames 50k + 20 … are read back at other real frames. Tests that name frames of an
// edit or a join ask here instead of assuming the plain grid.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { buildTempoWarp, realFramesDone, realRangeOf, warpBeatFrames, type TempoWarp, type TempoWarpSpec } from '../../web/generation/tempo-warp.ts';
import { beatFramesOf, windowCount } from '../../web/generation/window.ts';
import { ownerWindow } from '../../web/generation/edits.ts';
import { repoRoot } from './browser.ts';

const spec = JSON.parse(readFileSync(path.join(repoRoot, 'public/models/spec.json'), 'utf8')) as {
  tempoWarp?: TempoWarpSpec; fps: number; windowFrames: number; seedFrames: number; hopFrames: number; maxBeats: number;
};

export class WarpGrid {
  readonly warp: TempoWarp | null;
  private readonly moved = new Map<number, number>();

  /** `beatsSeconds`: the dance's beats (its JSON export's `beats`); `frames`: its frame count. */
  constructor(beatsSeconds: readonly number[], private readonly frames: number) {
    const beats = beatFramesOf(beatsSeconds, spec.fps, frames);
    const w = spec.tempoWarp ? buildTempoWarp(beats, frames, spec.fps, spec.tempoWarp) : null;
    const moved = w ? warpBeatFrames(beats, w) : beats;
    this.warp = w && !w.identity && moved.length === beats.length ? w : null;
    if (this.warp) beats.forEach((b, i) => this.moved.set(b, moved[i]));
  }

  /** The first real frame that reads frame `w` of the engine's grid or later. */
  real(w: number): number {
    if (!this.warp) return w;
    let n = 0;
    while (n < this.warp.realFrames && this.warp.tau[n] < w) n++;
    return n;
  }

  /** Real frames [from, to) an edit at `beatFrame` may change: its window and the re-seeded next. */
  editSpan(beatFrame: number): [number, number] {
    const k = ownerWindow(this.moved.get(beatFrame) ?? beatFrame, spec);
    const first = k * spec.hopFrames + spec.seedFrames;
    const end = (k + 1) * spec.hopFrames + spec.windowFrames;
    if (!this.warp) return [first, end];
    // The real frames the warp's read-back takes from those frames, and one on each side
    // (the real-grid hold of an edited stretch is bent back by the frame after it).
    const r = realRangeOf(this.warp, first, end);
    return [r.startFrame - 1, r.startFrame + r.frameCount + 1];
  }

  /** Windows the engine runs for the whole song (of the warped grid when there is one). */
  windowCount(): number {
    return windowCount(this.warp ? this.warp.warpedFrames : this.frames, spec);
  }

  /** Real frames of the dance once its first window is done. */
  framesAfterFirstWindow(): number {
    return this.warp ? realFramesDone(this.warp, spec.windowFrames) : Math.min(spec.windowFrames, this.frames);
  }
}
