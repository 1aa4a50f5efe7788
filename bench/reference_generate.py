"""Python reference of the whole-song generation engine (web/generation/engine.ts).

Same windowing, the same seeded noise (mulberry32 + Box-Muller, bit for bit), the same
networks run by onnxruntime (CPU), the same feet on the floor (web/motion/grounding.ts) and foot shape (web/motion/foot-shape.ts). Used by the parity test (TypeScript engines against
this) and by the generation benchmark (the same song, in the same run).

  reference_generate.py --models DIR --features DIR --out FILE.f32 [--seed N] [--seed-index I]

--features DIR holds features.json + motion.f32 (docs/ARCHITECTURE.md "Feature file").
Writes positions (frames x joints x 3 float32 LE) to --out and prints one JSON line:
{frames, joints, windows, firstWindowMs, totalMs, loadMs}.

  reference_generate.py --models DIR --serve
loads the networks once, then answers one JSON line per request line on stdin,
{"features": DIR, "seed": N, "maxWindows": K or null} -> {"windows", "firstWindowMs", "totalMs"}
(the benchmark times generation without Python's start-up).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort

# The foot shaping is the evaluation's own (models/danceanyway/eval/foot_shape.py, numpy only).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "models"))
from danceanyway.eval.foot_shape import FootShape, foot_bones, shape_feet  # noqa: E402
from danceanyway.eval import tempo_warp as TW  # noqa: E402

M32 = 0xFFFFFFFF


class Mulberry32:
    def __init__(self, seed: int) -> None:
        self.state = seed & M32

    def next_uniform(self) -> float:
        self.state = (self.state + 0x6D2B79F5) & M32
        t = self.state
        t = ((t ^ (t >> 15)) * (t | 1)) & M32
        t ^= (t + ((t ^ (t >> 7)) * (t | 61))) & M32
        return ((t ^ (t >> 14)) & M32) / 4294967296.0


class GaussianNoise:
    def __init__(self, seed: int) -> None:
        self.uniform = Mulberry32(seed)
        self.spare: float | None = None

    def next(self) -> float:
        if self.spare is not None:
            value, self.spare = self.spare, None
            return value
        radius = math.sqrt(-2.0 * math.log(1.0 - self.uniform.next_uniform()))
        angle = 2.0 * math.pi * self.uniform.next_uniform()
        self.spare = radius * math.sin(angle)
        return radius * math.cos(angle)

    def array(self, shape: tuple[int, ...]) -> np.ndarray:
        n = int(np.prod(shape))
        return np.array([self.next() for _ in range(n)], dtype=np.float32).reshape(shape)


def window_count(total: int, T: int, hop: int) -> int:
    return 1 if total <= T else math.ceil((total - T) / hop) + 1


def beat_frames_of(times, fps: float, total: int) -> list[int]:
    frames = sorted({math.floor(fps * t + 0.5) for t in times if math.isfinite(t)})  # JS Math.round
    return [f for f in frames if 0 <= f < total]


def beats_in_window(frames: list[int], start: int, T: int, K: int) -> list[int]:
    inside = [f - start for f in frames if 0 <= f - start < T]
    if len(inside) <= K:
        return inside
    stride = math.ceil(len(inside) / K)
    return inside[::stride]


def key_frames(beats: list[int], subdivision: int) -> list[int]:
    keys: list[int] = []
    for i, b in enumerate(beats):
        if subdivision == 2 and i > 0 and b - beats[i - 1] >= 2:
            keys.append((beats[i - 1] + b) // 2)
        keys.append(b)
    return keys


def normalize(poses: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(poses.astype(np.float64), axis=-1, keepdims=True)
    ok = (n > 1e-8) & np.isfinite(n)
    out = np.where(ok, poses / np.where(ok, n, 1.0), np.broadcast_to(fallback, poses.shape))
    return out.astype(np.float32)


def forward_kinematics(bones: np.ndarray, lengths: np.ndarray, root: np.ndarray, parents, children) -> np.ndarray:
    pos = np.zeros(bones.shape[:-2] + (len(parents), 3), np.float32)
    pos[..., parents.index(-1), :] = root
    placed = {parents.index(-1)}
    order = []
    while len(order) < len(children):
        for b, c in enumerate(children):
            if c not in placed and parents[c] in placed:
                order.append(b)
                placed.add(c)
    for b in order:
        c = children[b]
        pos[..., c, :] = pos[..., parents[c], :] + bones[..., b, :] * np.float32(lengths[b])
    return pos


FOOT_POINTS = ("left_heel", "left_toe", "right_heel", "right_toe")


JOIN_EASE_FRAMES = 5


def ground_frames(positions: np.ndarray, feet: list[int], ease_join: bool) -> np.ndarray:
    """Shifts each frame of (F, J, 3) positions in place so its lowest foot point is at y = 0,
    the first frame's shift eased in over JOIN_EASE_FRAMES at a join; returns the shifts."""
    shifts = -positions[:, feet, 1].min(axis=1)
    if ease_join:
        i = np.arange(min(len(shifts), JOIN_EASE_FRAMES))
        shifts[i] -= shifts[0] * (1 - (i + 1) / (JOIN_EASE_FRAMES + 1))
    positions[..., 1] += shifts[:, None]
    return shifts


def contact_weight(height: np.ndarray, speed: np.ndarray) -> np.ndarray:
    low = np.clip((0.03 - height) / 0.015, 0.0, 1.0)
    slow = np.clip((0.3 - speed) / 0.15, 0.0, 1.0)
    return low * slow


def hold_stance(positions: np.ndarray, root_step_xz: np.ndarray, feet: list[int], root_joint: int,
                fps: float) -> np.ndarray:
    """(F + 1, J, 3) grounded frames f0 − 1 … and the network's root steps (F, 2) into the F
    frames -> (F, 2) step corrections that hold feet in contact still (grounding.ts holdStance)."""
    pos = positions.astype(np.float64)
    rel = pos[:, feet][..., [0, 2]] - pos[:, root_joint, None][..., [0, 2]]
    step = root_step_xz.astype(np.float64)[:, None, :] + rel[1:] - rel[:-1]
    height = np.maximum(pos[:-1, feet, 1], pos[1:, feet, 1])
    weight = contact_weight(height, np.linalg.norm(step, axis=-1) * fps)
    return -(weight[..., None] * step).sum(axis=1) / np.maximum(weight.sum(axis=1), 0.5)[:, None]


class ReferenceEngine:
    def __init__(self, models: Path, threads: int = 1) -> None:
        self.spec = json.loads((models / "spec.json").read_text())
        self.seeds = json.loads((models / "seeds.json").read_text())["seeds"]
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = threads
        opts.inter_op_num_threads = 1
        self.sessions = {name: ort.InferenceSession(str(models / self.spec["models"][name]["file"]), opts,
                                                     providers=["CPUExecutionProvider"])
                         for name in ("bps", "rps", "traj")}
        self.foot_shape = FootShape.from_spec(self.spec)
        self.feet = foot_bones(self.spec["joints"], self.spec["boneChildren"], self.spec["boneLengths"]) if self.foot_shape else []
        self.tempo_warp = TW.TempoWarpSpec.from_spec(self.spec)

    def generate_warped(self, motion: np.ndarray, beat_times, seed: int, seed_index: int | None,
                        silence: np.ndarray | None):
        """web/generation/warped-dance.ts: the dance of the tempo-warped song, read back at the
        song's frames, feet in contact held again there; None when the warp is the identity."""
        s = self.spec
        total, fps = motion.shape[0], s["fps"]
        beats = np.asarray(beat_frames_of(beat_times, fps, total), np.int64)
        warp = TW.build(beats, total, fps, self.tempo_warp)
        warped_beats = TW.warp_beat_frames(beats, warp)
        if warp.identity or len(warped_beats) != len(beats):
            return None
        warped, count, first_s, total_s = self._generate(TW.warp_rows(motion, warp), [f / fps for f in warped_beats],
                                                         seed, seed_index, silence, None)
        feet = [s["joints"].index(name) for name in FOOT_POINTS]
        raw = TW.unwarp_frames(warped, warp, s["parents"], s["boneChildren"], s["boneLengths"], feet).astype(np.float64)
        root_joint = s["parents"].index(-1)
        held = np.zeros((total, 2))
        if total > 1:
            steps = raw[1:, root_joint][:, [0, 2]] - raw[:-1, root_joint][:, [0, 2]]
            held[1:] = np.cumsum(hold_stance(raw, steps, feet, root_joint, fps), axis=0)
        raw[:, :, 0] += held[:, None, 0]
        raw[:, :, 2] += held[:, None, 1]
        return raw.astype(np.float32), count, first_s, total_s

    def generate(self, motion: np.ndarray, beat_times, seed: int = 0, seed_index: int | None = None,
                 silence: np.ndarray | None = None, max_windows: int | None = None):
        if self.tempo_warp is not None and max_windows is None:
            out = self.generate_warped(motion, beat_times, seed, seed_index, silence)
            if out is not None:
                return out
        return self._generate(motion, beat_times, seed, seed_index, silence, max_windows)

    def _generate(self, motion: np.ndarray, beat_times, seed: int, seed_index: int | None,
                  silence: np.ndarray | None, max_windows: int | None):
        s = self.spec
        T, S, K, hop, fps = s["windowFrames"], s["seedFrames"], s["maxBeats"], s["hopFrames"], s["fps"]
        B = len(s["boneChildren"])
        D = motion.shape[1]
        total = motion.shape[0]
        idx = seed % len(self.seeds) if seed_index is None else seed_index
        entry = self.seeds[idx]
        seed_poses = np.asarray(entry["poses"], np.float32).reshape(S, B, 3)
        last_root = np.array([0.0, entry["rootHeight"], 0.0], np.float32)
        feet = [s["joints"].index(name) for name in FOOT_POINTS]
        root_joint = s["parents"].index(-1)
        silence = np.zeros(D, np.float32) if silence is None else silence
        noise = GaussianNoise(seed)
        frames = beat_frames_of(beat_times, fps, total)
        count = window_count(total, T, hop)
        if max_windows is not None:
            count = min(count, max_windows)
        positions = np.zeros((total, len(s["parents"]), 3), np.float32)
        first_window_s = None
        t_start = time.perf_counter()
        for k in range(count):
            start = k * hop
            audio = np.tile(silence, (T, 1)).astype(np.float32)
            rows = motion[start:min(start + T, total)]
            audio[: len(rows)] = rows
            sub = int(s.get("keySubdivision", 1))
            beats = key_frames(beats_in_window(frames, start, T, -(-K // sub)), sub)
            bf = np.zeros((1, K), np.int64)
            bm = np.zeros((1, K), np.float32)
            sbm = np.zeros((1, K), np.float32)
            for i, f in enumerate(beats):
                bf[0, i], bm[0, i], sbm[0, i] = f, 1.0, 1.0 if f < S else 0.0
            bps_noise = noise.array((1, K, s["noise"]["bps"]))
            rps_noise = noise.array((1, T, s["noise"]["rps"]))
            (beat_poses,) = self.sessions["bps"].run(None, {
                "audio": audio[None], "beat_frames": bf, "beat_mask": bm, "seed_poses": seed_poses[None],
                "seed_beat_mask": sbm, "noise": bps_noise})
            beat_poses = normalize(beat_poses[0], seed_poses[S - 1])
            X = np.zeros((T, B, 3), np.float32)
            mask = np.zeros(T, np.float32)
            X[:S], mask[:S] = seed_poses, 1.0
            stride = int(s.get("keyStride", 1))  # RPS given every stride-th key after the seed
            for r, i in enumerate([i for i, f in enumerate(beats) if f >= S]):
                if r % stride == 0:
                    X[beats[i]], mask[beats[i]] = beat_poses[i], 1.0
            (poses,) = self.sessions["rps"].run(None, {"audio": audio[None], "poses": X[None],
                                                       "pose_mask": mask[None], "noise": rps_noise})
            poses = normalize(poses[0], seed_poses[S - 1])
            if self.foot_shape is not None:  # web/motion/foot-shape.ts
                poses = shape_feet(poses, self.feet, self.foot_shape)
            (disp,) = self.sessions["traj"].run(None, {"poses": poses[None]})
            disp = disp[0]
            first = 0 if k == 0 else S
            root = np.zeros((T, 3), np.float32)
            root[max(first - 1, 0)] = last_root
            for t in range(max(first, 1), T):
                root[t] = root[t - 1] + disp[t]
            seed_poses = poses[T - S:].copy()
            kept = min(T - first, total - (start + first))
            placed = forward_kinematics(
                poses[first:first + kept], s["boneLengths"], root[first:first + kept], s["parents"], s["boneChildren"])
            shifts = ground_frames(placed, feet, k > 0)  # height from the feet (web/motion/grounding.ts)
            f0 = start + first
            positions[f0:f0 + kept] = placed
            lo = max(f0, 1)  # frame 0 has no step
            held = np.cumsum(hold_stance(positions[lo - 1:f0 + kept], disp[lo - start:f0 + kept - start, [0, 2]],
                                         feet, root_joint, fps), axis=0)
            positions[lo:f0 + kept, :, 0] += held[:, None, 0]
            positions[lo:f0 + kept, :, 2] += held[:, None, 1]
            root[T - 1, 1] += shifts[-1]
            root[T - 1, [0, 2]] += held[-1] if len(held) else 0.0
            last_root = root[T - 1].copy()
            if first_window_s is None:
                first_window_s = time.perf_counter() - t_start
        return positions, count, first_window_s or 0.0, time.perf_counter() - t_start


def read_features(folder: Path) -> tuple[np.ndarray, list[float]]:
    meta = json.loads((folder / "features.json").read_text())
    dims = sum(part["size"] for part in meta["layout"])
    motion = np.fromfile(folder / meta["files"]["motion"], dtype="<f4").reshape(meta["motionFrames"], dims)
    return motion, list(meta["beatTimesSeconds"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", type=Path, required=True)
    ap.add_argument("--features", type=Path)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--serve", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seed-index", type=int, default=None)
    ap.add_argument("--silence", type=Path, default=None, help="73 float32 LE: the feature row of silence")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    t0 = time.perf_counter()
    engine = ReferenceEngine(args.models, args.threads)
    load_s = time.perf_counter() - t0
    if args.serve:
        print(json.dumps({"ready": True, "loadMs": load_s * 1e3}), flush=True)
        for line in sys.stdin:
            request = json.loads(line)
            motion, beats = read_features(Path(request["features"]))
            _, count, first_s, total_s = engine.generate(motion, beats, request.get("seed", 0),
                                                         max_windows=request.get("maxWindows"))
            print(json.dumps({"windows": count, "firstWindowMs": first_s * 1e3, "totalMs": total_s * 1e3}), flush=True)
        return
    if args.features is None or args.out is None:
        ap.error("--features and --out are required unless --serve")
    motion, beats = read_features(args.features)
    silence = np.fromfile(args.silence, dtype="<f4") if args.silence else None
    positions, count, first_s, total_s = engine.generate(motion, beats, args.seed, args.seed_index, silence)
    positions.astype("<f4").tofile(args.out)
    print(json.dumps({"frames": positions.shape[0], "joints": positions.shape[1], "windows": count,
                      "firstWindowMs": first_s * 1e3, "totalMs": total_s * 1e3, "loadMs": load_s * 1e3}))


if __name__ == "__main__":
    main()
