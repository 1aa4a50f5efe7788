"""Python reference of whole-song generation with the three ONNX models (onnxruntime).

Follows METHOD.md "Generating a whole song" and ARCHITECTURE.md "Models":
- window k covers frames [50k, 50k + 70); the song's features are padded at the end
  with the feature row of silence (`silence`, as the TS engine; zeros if not given;
  the padded frames are trimmed and no beat falls in them);
- window 0's seed is 20 frames of the seed bank (`seeds.json`); window k > 0's seed is
  the last 20 frames that window k − 1 produced (frames 50k … 50k + 19);
- per window: BPS on the window's beats (beat frames local to the window, padded with
  0; over 20 beats keeps every ceil(n/20)-th, as the TS engine; `seed_beat_mask` = 1
  for beats before frame 20), then RPS on X
  (seed at frames 0–19, BPS poses at the beat frames ≥ 20, zeros elsewhere; mask m),
  then, when spec.json has `footShape`, both feet are put back in the capture's
  shape (foot_shape.py, as web/motion/foot-shape.ts), then the trajectory model on
  RPS's poses;
- window 0 keeps all its 70 frames (its frames 0–19 are RPS's rendering of the seed);
  window k > 0 keeps frames 20–69; the root path continues by summing the kept root
  displacements from the last kept root position; then, as web/motion/grounding.ts,
  every kept frame's root height is set so that its lowest foot point (heels, toes;
  with `bone_lengths_m`) is at y = 0 (the summed vertical displacements drift; eased in
  over 5 frames after a join), and
  each step's horizontal root motion is corrected so feet in contact stay still;
- bone vectors are normalized; one left at zero length takes the seed's last frame's;
- noise: the web app's mulberry32 + Box–Muller stream (noise.py) seeded with
  `noise_seed`, drawn window by window (BPS then RPS), and the seed-bank entry
  defaults to noise_seed mod the bank size, as in web/generation/engine.ts: the same
  song + seed gives the same dance here and in the browser (up to float rounding);
- when spec.json has `tempoWarp`, dance() runs generate() on the tempo-warped features
  and beats, reads the positions back at the song's frames (tempo_warp.unwarp_frames)
  and holds feet in contact there again (hold_on_real_grid), as
  web/generation/tempo-warp.ts and warped-dance.ts.

Switches: `seed_conditioning=False` feeds no seed to any window (zeros, masks 0; BPS
poses then go into X at every beat, also before frame 20), for the window-join test;
`use_beat_poses=False` leaves X without BPS poses, as the −BPS ablation was trained.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol

import numpy as np

from ..data.skeleton import BONE_CHILDREN, JOINT_NAMES, NUM_BONES, PARENTS, ROOT_JOINT
from . import foot_shape as FS
from . import tempo_warp as TW
from .features import world_positions
from .floor import FOOT_POINTS, ground_shifts, lowest_foot, stance_corrections
from .noise import GaussianNoise

MODEL_INPUTS = {
    "bps": ("audio", "beat_frames", "beat_mask", "seed_poses", "seed_beat_mask", "noise"),
    "rps": ("audio", "poses", "pose_mask", "noise"),
    "traj": ("poses",),
}
MODEL_OUTPUTS = {"bps": "beat_poses", "rps": "poses_out", "traj": "root_disp"}


@dataclass(frozen=True)
class GenerationConfig:
    seed_conditioning: bool = True
    use_beat_poses: bool = True
    seed_index: int | None = None  # seed-bank entry for window 0; None: noise_seed mod bank size
    # feet on the floor (web/motion/grounding.ts): root height from the lowest foot point,
    # planted feet held still; False: the trajectory network's root path as summed (it drifts)
    ground_feet: bool = True


@dataclass
class GeneratedDance:
    poses: np.ndarray  # (T, 22, 3) unit bone vectors
    root: np.ndarray  # (T, 3) root positions, metres, starting at root_start
    window_starts: list[int]  # first frame of every window
    first_new_frames: list[int]  # first kept frame of every window after window 0 (the joins)


@dataclass
class Dance:
    """What the metrics read: joint positions and where generation windows join."""

    positions: np.ndarray  # (T, 23, 3) world positions, metres
    joins: list[int]  # first frame of each window's kept output after window 0


class Dancer(Protocol):
    """Anything that dances to a song's 10 fps features: the ONNX models, or a test dancer."""

    def dance(self, audio: np.ndarray, beat_frames: np.ndarray, noise_seed: int,
              cfg: GenerationConfig = GenerationConfig()) -> Dance: ...


def _unit(v: np.ndarray, fallback: np.ndarray | None = None) -> np.ndarray:
    """Unit vectors along the last axis; zero-length or non-finite ones become `fallback`'s."""
    norm = np.linalg.norm(v.astype(np.float64), axis=-1, keepdims=True)
    ok = (norm > 1e-8) & np.isfinite(norm)
    out = v / np.where(ok, norm, 1.0)
    if fallback is not None:
        out = np.where(ok, out, np.broadcast_to(fallback, v.shape))
    return out.astype(np.float32)


def hold_on_real_grid(raw: np.ndarray) -> np.ndarray:
    """Feet in contact held again on the song's grid after the tempo warp's interpolation
    (web/generation/warped-dance.ts): each step's hold correction (floor.stance_corrections
    on the interpolated frames, their own root steps) summed along the dance and added to x, z."""
    pos = raw.astype(np.float64)
    steps = pos[1:, ROOT_JOINT][:, [0, 2]] - pos[:-1, ROOT_JOINT][:, [0, 2]]
    held = np.zeros((len(pos), 2))
    if len(pos) > 1:
        held[1:] = np.cumsum(stance_corrections(pos, steps, ROOT_JOINT), axis=0)
    out = pos.copy()
    out[:, :, 0] += held[:, None, 0]
    out[:, :, 2] += held[:, None, 1]
    return out.astype(np.float32)


def pad_song(audio: np.ndarray, frames: int, silence: np.ndarray | None) -> np.ndarray:
    """(T, D) features → (frames, D), rows past the song's end = the silence row (zeros if None)."""
    song = np.zeros((frames, audio.shape[1]), dtype=np.float32)
    if silence is not None:
        song[:] = np.asarray(silence, dtype=np.float32)
    song[: len(audio)] = audio
    return song


def beats_in_window(beat_frames: np.ndarray, start: int, window: int, max_beats: int) -> np.ndarray:
    """Beat frames inside [start, start + window) as window frames; over max_beats keeps every ceil(n/max)-th."""
    inside = beat_frames[(beat_frames >= start) & (beat_frames < start + window)] - start
    if len(inside) <= max_beats:
        return inside
    return inside[:: -(-len(inside) // max_beats)]


def key_frames(beats: np.ndarray, subdivision: int) -> np.ndarray:
    """A window's key-pose frames from its sorted beats (window.ts keyFrames): the beats, and
    with subdivision 2 also ⌊(a + b) / 2⌋ between each two beats a, b with a frame between."""
    beats = np.asarray(beats, dtype=np.int64)
    if subdivision == 1 or len(beats) < 2:
        return beats
    if subdivision != 2:
        raise ValueError(f"keySubdivision {subdivision}: should be 1 or 2")
    gaps = np.diff(beats)
    mids = ((beats[:-1] + beats[1:]) // 2)[gaps >= 2]
    return np.sort(np.concatenate([beats, mids]))


def key_frame_rows(beat_frames: np.ndarray, beat_count: np.ndarray, subdivision: int,
                   max_keys: int) -> tuple[np.ndarray, np.ndarray]:
    """Training windows' (N, K₀) beat frames and counts → (N, max_keys) key frames and counts
    (key_frames of each row's real beats, zero-padded). A row whose keys would not fit raises."""
    n = len(beat_frames)
    frames = np.zeros((n, max_keys), np.int64)
    counts = np.zeros(n, np.int64)
    for i in range(n):
        keys = key_frames(beat_frames[i, :int(beat_count[i])], subdivision)
        if len(keys) > max_keys:
            raise ValueError(f"window {i}: {len(keys)} key frames do not fit {max_keys} BPS tokens "
                             f"(bps.max_beats should be at least 2 · beats − 1)")
        frames[i, :len(keys)] = keys
        counts[i] = len(keys)
    return frames, counts


def window_keys(beat_frames: np.ndarray, start: int, window: int, max_beats: int, subdivision: int) -> np.ndarray:
    """The key frames of the window at `start`: its beats (at most ⌈max_beats / subdivision⌉), subdivided."""
    return key_frames(beats_in_window(beat_frames, start, window, -(-max_beats // subdivision)), subdivision)


def load_seed_bank(path: Path, seed_frames: int) -> np.ndarray:
    """seeds.json → (S, seed_frames, 22, 3) unit bones.

    Accepts a list of entries or an object with `seeds`; an entry is the nested or
    flat pose array itself or an object whose `poses` holds it.
    """
    raw = json.loads(path.read_text())
    entries = raw.get("seeds") if isinstance(raw, dict) else raw
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"{path}: expected a non-empty list of seeds (or {{seeds: [...]}})")
    bank = []
    for i, entry in enumerate(entries):
        values = entry.get("poses") if isinstance(entry, dict) else entry
        array = np.asarray(values, dtype=np.float32)
        if array.size != seed_frames * NUM_BONES * 3:
            raise ValueError(f"{path}: seed {i} has {array.size} numbers, expected "
                             f"{seed_frames}×{NUM_BONES}×3 = {seed_frames * NUM_BONES * 3}")
        bank.append(_unit(array.reshape(seed_frames, NUM_BONES, 3)))
    return np.stack(bank)


class DanceModel:
    """The exported BPS, RPS and trajectory models of one folder (spec.json + ONNX + seeds)."""

    def __init__(self, folder: Path, threads: int = 1, beat_poses: bool = True,
                 silence: np.ndarray | None = None, bone_lengths_m: np.ndarray | None = None) -> None:
        """beat_poses=False: the −BPS ablation (no bps.onnx needed, none of its poses used);
        silence: the (73,) feature row of silence that pads the last window (default zeros);
        bone_lengths_m: lengths for dance()'s positions instead of the spec's (the evaluation
        rebuilds every row with the dataset's, so only directions and root paths differ)."""
        import onnxruntime as ort  # deferred: the metrics need no onnxruntime

        self.folder = folder
        self.beat_poses = beat_poses
        self.silence = silence
        spec_path = folder / "spec.json"
        if not spec_path.is_file():
            raise FileNotFoundError(f"{spec_path}: no model spec (export the models first)")
        self.spec = json.loads(spec_path.read_text())
        for key in ("windowFrames", "seedFrames", "hopFrames", "maxBeats", "noise", "boneLengths", "models"):
            if key not in self.spec:
                raise ValueError(f"{spec_path}: missing field {key!r}")
        self.window = int(self.spec["windowFrames"])
        self.seed_frames = int(self.spec["seedFrames"])
        self.hop = int(self.spec["hopFrames"])
        self.max_beats = int(self.spec["maxBeats"])
        self.key_subdivision = int(self.spec.get("keySubdivision", 1))
        # RPS is given every keyStride-th key pose after the seed (BPS still reads every beat).
        self.key_stride = int(self.spec.get("keyStride", 1))
        if self.key_stride < 1:
            raise ValueError(f"{spec_path}: keyStride {self.key_stride}: should be at least 1")
        self.noise_dims = {"bps": int(self.spec["noise"]["bps"]), "rps": int(self.spec["noise"]["rps"])}
        self.spec_bone_lengths_m = np.asarray(self.spec["boneLengths"], dtype=np.float64)
        self.bone_lengths_m = self.spec_bone_lengths_m if bone_lengths_m is None else np.asarray(bone_lengths_m)
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        self.sessions = {}
        for name in ("bps", "rps", "traj"):
            entry = self.spec["models"].get(name)
            if entry is None:
                if name == "bps" and not beat_poses:
                    continue
                raise ValueError(f"{spec_path}: models.{name} missing")
            model_path = folder / entry["file"]
            session = ort.InferenceSession(str(model_path), options, providers=["CPUExecutionProvider"])
            inputs = {i.name for i in session.get_inputs()}
            expected = set(MODEL_INPUTS[name])
            if inputs != expected:
                raise ValueError(f"{model_path}: inputs {sorted(inputs)}, expected {sorted(expected)}")
            self.sessions[name] = session
        # The engine's foot shaping (web/motion/foot-shape.ts), when the spec carries it.
        self.foot_shape = FS.FootShape.from_spec(self.spec)
        self.feet = (FS.foot_bones(self.spec["joints"], self.spec["boneChildren"], self.spec_bone_lengths_m)
                     if self.foot_shape else [])
        self.tempo_warp = TW.TempoWarpSpec.from_spec(self.spec)
        self.seed_bank = load_seed_bank(folder / "seeds.json", self.seed_frames)
        raw_seeds = json.loads((folder / "seeds.json").read_text())
        entries = raw_seeds.get("seeds", []) if isinstance(raw_seeds, dict) else []
        self.seed_root_heights = [float(e.get("rootHeight", 0.0)) if isinstance(e, dict) else 0.0 for e in entries]

    def dance(self, audio: np.ndarray, beat_frames: np.ndarray, noise_seed: int,
              cfg: GenerationConfig = GenerationConfig()) -> Dance:
        """generate() rebuilt into joint positions with the spec's bone lengths (tempo-warped
        when the spec says so)."""
        if self.tempo_warp is not None:
            frames = audio.shape[0]
            beats = np.asarray(beat_frames, dtype=np.int64)
            beats = np.unique(beats[(beats >= 0) & (beats < frames)])
            warp = TW.build(beats, frames, float(self.spec["fps"]), self.tempo_warp)
            warped_beats = TW.warp_beat_frames(beats, warp)
            if not warp.identity and len(warped_beats) == len(beats):
                dance = self.generate(TW.warp_rows(audio, warp), warped_beats, noise_seed, cfg, silence=self.silence)
                feet = [JOINT_NAMES.index(name) for name in FOOT_POINTS]
                placed = world_positions(dance.poses, dance.root, self.bone_lengths_m)
                positions = hold_on_real_grid(TW.unwarp_frames(placed, warp, list(PARENTS), list(BONE_CHILDREN),
                                                               self.bone_lengths_m, feet))
                joins = [int(np.searchsorted(warp.tau, f, side="left")) for f in dance.first_new_frames]
                return Dance(positions, [f for f in joins if f < frames])
        dance = self.generate(audio, beat_frames, noise_seed, cfg, silence=self.silence)
        return Dance(world_positions(dance.poses, dance.root, self.bone_lengths_m),
                     [f for f in dance.first_new_frames if f < len(dance.poses)])

    def _run(self, name: str, feeds: dict[str, np.ndarray]) -> np.ndarray:
        return self.sessions[name].run([MODEL_OUTPUTS[name]], feeds)[0]

    def generate(self, audio: np.ndarray, beat_frames: np.ndarray, noise_seed: int,
                 cfg: GenerationConfig = GenerationConfig(),
                 root_start: np.ndarray | None = None, silence: np.ndarray | None = None) -> GeneratedDance:
        """Dance for a whole song: audio (T, 73) raw features, beat frames (K,) on the 10 fps grid."""
        if audio.ndim != 2 or audio.shape[0] < 1:
            raise ValueError(f"audio features (T, D) expected, got {audio.shape}")
        if not self.beat_poses:
            cfg = replace(cfg, use_beat_poses=False)
        frames = audio.shape[0]
        w, s, hop = self.window, self.seed_frames, self.hop
        windows = 1 + max(0, int(np.ceil((frames - w) / hop)))
        padded = (windows - 1) * hop + w
        song = pad_song(audio, padded, silence)
        beats = np.asarray(beat_frames, dtype=np.int64)
        beats = np.unique(beats[(beats >= 0) & (beats < frames)])
        noise = GaussianNoise(noise_seed)
        poses = np.zeros((padded, NUM_BONES, 3), dtype=np.float32)
        root = np.zeros((padded, 3), dtype=np.float64)
        seed_index = (noise_seed if cfg.seed_index is None else cfg.seed_index) % len(self.seed_bank)
        if root_start is None:  # the seed's own root height when the bank records it
            heights = self.seed_root_heights
            root_start = np.array([0.0, heights[seed_index] if seed_index < len(heights) else 0.0, 0.0])
        root[0] = root_start
        starts = [k * hop for k in range(windows)]
        for k, start in enumerate(starts):
            seed = self.seed_bank[seed_index] if k == 0 else poses[start : start + s]
            out_poses, disp = self.run_window(song[start : start + w], window_keys(beats, start, w, self.max_beats, self.key_subdivision),
                                              seed, noise, cfg)
            first = 0 if k == 0 else s
            poses[start + first : start + w] = out_poses[first:]
            for t in range(max(first, 1), w):
                root[start + t] = root[start + t - 1] + disp[t]
            if cfg.ground_feet:
                self._ground(poses, root, disp, start, first)
        return GeneratedDance(poses[:frames], root[:frames], starts, [st + s for st in starts[1:]])

    def _ground(self, poses: np.ndarray, root: np.ndarray, disp: np.ndarray, start: int, first: int) -> None:
        """web/motion/grounding.ts on the window's new frames, in place on `root`: each frame's
        lowest foot point on y = 0, then each step's horizontal root motion corrected so feet
        in contact stay still (frame 0 has no step)."""
        end = start + self.window
        kept = slice(start + first, end)
        root[kept, 1] += ground_shifts(lowest_foot(world_positions(poses[kept], root[kept], self.bone_lengths_m)), first > 0)
        lo = max(start + first, 1)
        span = slice(lo - 1, end)
        placed = world_positions(poses[span], root[span], self.bone_lengths_m)
        held = stance_corrections(placed, disp[lo - start:, [0, 2]], ROOT_JOINT)
        root[lo:end, 0] += np.cumsum(held[:, 0])
        root[lo:end, 2] += np.cumsum(held[:, 1])

    def run_window(self, audio: np.ndarray, local_beats: np.ndarray, seed: np.ndarray,
                   noise: GaussianNoise, cfg: GenerationConfig) -> tuple[np.ndarray, np.ndarray]:
        """One window, BPS → RPS (→ foot shape) → trajectory: `audio` (T, 73) raw features,
        `local_beats` beat frames in [0, T), `seed` (T_S, bones, 3) the seed poses; returns
        the window's unit-bone poses (T, bones, 3) and root displacements (T, 3), metres.
        generate() chains these; where_lost.py runs single windows from the data's seeds."""
        w, s, kmax = self.window, self.seed_frames, self.max_beats
        n = len(local_beats)
        fallback = seed[s - 1]
        beat_frames = np.zeros((1, kmax), dtype=np.int64)
        beat_frames[0, :n] = local_beats
        beat_mask = np.zeros((1, kmax), dtype=np.float32)
        beat_mask[0, :n] = 1.0
        seed_poses = np.zeros((1, s, NUM_BONES, 3), dtype=np.float32)
        seed_beat_mask = np.zeros((1, kmax), dtype=np.float32)
        if cfg.seed_conditioning:
            seed_poses[0] = seed
            seed_beat_mask[0, :n] = (local_beats < s).astype(np.float32)
        bps_noise = noise.array((1, kmax, self.noise_dims["bps"]))
        rps_noise = noise.array((1, w, self.noise_dims["rps"]))
        x = np.zeros((1, w, NUM_BONES, 3), dtype=np.float32)
        mask = np.zeros((1, w), dtype=np.float32)
        if cfg.seed_conditioning:
            x[0, :s] = seed
            mask[0, :s] = 1.0
        if cfg.use_beat_poses and n > 0:
            beat_poses = _unit(self._run("bps", {
                "audio": audio[None], "beat_frames": beat_frames, "beat_mask": beat_mask,
                "seed_poses": seed_poses, "seed_beat_mask": seed_beat_mask, "noise": bps_noise,
            }), fallback)
            given = [i for i, frame in enumerate(local_beats) if frame >= s or not cfg.seed_conditioning]
            for i in given[:: self.key_stride]:
                x[0, local_beats[i]] = beat_poses[0, i]
                mask[0, local_beats[i]] = 1.0
        out = _unit(self._run("rps", {"audio": audio[None], "poses": x, "pose_mask": mask, "noise": rps_noise}),
                    fallback)
        if self.foot_shape is not None:
            out[0] = FS.shape_feet(out[0], self.feet, self.foot_shape)
        disp = self._run("traj", {"poses": out.astype(np.float32)})
        return out[0], disp[0].astype(np.float64)
