"""The ONNX whole-song generation reference, on tiny real ONNX graphs (eval_fixtures)."""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from danceanyway.eval.features import world_positions
from danceanyway.eval.floor import JOIN_EASE_FRAMES, lowest_foot
from danceanyway.eval.generate import DanceModel, GenerationConfig, beats_in_window, load_seed_bank, pad_song
from danceanyway.eval.noise import GaussianNoise, mulberry32
from eval_fixtures import BEAT_OFFSET, write_tiny_export


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    return DanceModel(write_tiny_export(tmp_path_factory.mktemp("export")))


def song(frames=173, period=6, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(frames, 73)).astype(np.float32), np.arange(2, frames, period)


def test_windows_cover_the_song_and_joins_follow_the_hop(model):
    audio, beats = song(173)
    dance = model.generate(audio, beats, noise_seed=1)
    assert dance.poses.shape == (173, 22, 3) and dance.root.shape == (173, 3)
    assert dance.window_starts == [0, 50, 100, 150]  # 150 + 70 ≥ 173: the last window is padded
    assert dance.first_new_frames == [70, 120, 170]
    np.testing.assert_allclose(np.linalg.norm(dance.poses, axis=-1), 1.0, rtol=1e-5)


def test_short_song_is_one_padded_window(model):
    audio, beats = song(33)
    dance = model.generate(audio, beats, noise_seed=1)
    assert dance.poses.shape == (33, 22, 3) and dance.window_starts == [0]


def test_same_seed_same_dance_other_seed_other_dance(model):
    audio, beats = song()
    a = model.generate(audio, beats, noise_seed=5)
    b = model.generate(audio, beats, noise_seed=5)
    c = model.generate(audio, beats, noise_seed=6)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert np.abs(a.poses - c.poses).max() > 1e-3


def test_seed_bank_conditions_window_zero_and_previous_frames_condition_the_rest(model):
    audio, beats = song()
    dance = model.generate(audio, beats, noise_seed=2, cfg=GenerationConfig(seed_index=1))
    # tiny BPS: a beat pose = last seed frame + C; RPS keeps X at the beat frames
    first_beat = int(beats[beats >= 20][0])
    np.testing.assert_allclose(dance.poses[first_beat], unit(model.seed_bank[1][19] + BEAT_OFFSET), atol=1e-5)
    np.testing.assert_allclose(dance.poses[:20], model.seed_bank[1], atol=1e-5)  # RPS keeps the seed frames
    for start in dance.window_starts[1:]:
        beat = next(b for b in beats if start + 20 <= b < start + 70 and b < len(dance.poses))
        expected = unit(dance.poses[start + 19] + BEAT_OFFSET)  # window k's seed ends at frame 50k + 19
        np.testing.assert_allclose(dance.poses[beat], expected, atol=1e-5)


def test_without_seed_conditioning_beats_get_no_seed(model):
    audio, beats = song()
    dance = model.generate(audio, beats, noise_seed=2, cfg=GenerationConfig(seed_conditioning=False, seed_index=0))
    for b in beats:  # every beat pose is BPS's answer to a zero seed, before frame 20 too
        np.testing.assert_allclose(dance.poses[b], unit(BEAT_OFFSET), atol=1e-5)
    assert np.abs(dance.poses[:20] - model.seed_bank[0]).max() > 0.1


def test_without_beat_poses_no_beat_is_pinned(model):
    audio, beats = song()
    dance = model.generate(audio, beats, noise_seed=2, cfg=GenerationConfig(use_beat_poses=False))
    late = beats[beats >= 20]
    assert np.abs(dance.poses[late] - unit(BEAT_OFFSET)).max() > 0.1


def test_root_path_continues_across_windows(model):
    audio, beats = song()
    start = np.array([1.0, 0.9, -2.0])
    dance = model.generate(audio, beats, noise_seed=3, root_start=start, cfg=GenerationConfig(ground_feet=False))
    np.testing.assert_allclose(dance.root[0], start)
    step = np.diff(dance.root, axis=0)
    np.testing.assert_allclose(step, 0.01 * dance.poses[1:, 0], atol=1e-6)  # tiny traj: 0.01 × bone 0


def test_grounded_feet_stand_on_the_floor_and_the_path_has_no_jumps(model):
    audio, beats = song()
    start = np.array([1.0, 0.9, -2.0])
    raw = model.generate(audio, beats, noise_seed=3, root_start=start, cfg=GenerationConfig(ground_feet=False))
    dance = model.generate(audio, beats, noise_seed=3, root_start=start)
    positions = world_positions(dance.poses, dance.root, model.bone_lengths_m)
    on_floor = np.ones(len(positions), bool)  # every frame but the first few after a join, eased in
    for join in dance.first_new_frames:
        on_floor[join: join + JOIN_EASE_FRAMES] = False
    np.testing.assert_allclose(lowest_foot(positions)[on_floor], 0.0, atol=1e-6)
    assert np.abs(lowest_foot(positions)).max() < 0.2
    np.testing.assert_array_equal(dance.poses, raw.poses)  # grounding moves the body, never the pose
    np.testing.assert_allclose(dance.root[0, [0, 2]], start[[0, 2]])
    # horizontal steps: the network's, plus at most a planted point's step (< 0.3 m/s = 0.03 m/frame)
    extra = np.linalg.norm(np.diff(dance.root[:, [0, 2]], axis=0) - np.diff(raw.root[:, [0, 2]], axis=0), axis=-1)
    assert extra.max() < 0.03


def test_spec_and_io_errors_name_the_file(tmp_path):
    folder = write_tiny_export(tmp_path / "m")
    spec = json.loads((folder / "spec.json").read_text())
    del spec["hopFrames"]
    (folder / "spec.json").write_text(json.dumps(spec))
    with pytest.raises(ValueError, match="hopFrames"):
        DanceModel(folder)
    with pytest.raises(FileNotFoundError, match="spec.json"):
        DanceModel(tmp_path / "absent")


def test_seed_bank_shapes(tmp_path):
    flat = tmp_path / "flat.json"
    flat.write_text(json.dumps([list(np.ones(20 * 22 * 3))]))
    assert load_seed_bank(flat, 20).shape == (1, 20, 22, 3)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"seeds": [[1.0, 2.0]]}))
    with pytest.raises(ValueError, match="seed 0 has 2 numbers"):
        load_seed_bank(bad, 20)


def test_noise_is_the_web_apps_stream_bit_for_bit():
    # values printed by web/generation/prng.ts (Mulberry32(42), GaussianNoise(7) filled 3 then 4, GaussianNoise(-5))
    np.testing.assert_array_equal(mulberry32(42, 0, 3), [0.6011037519201636, 0.44829055899754167, 0.8524657934904099])
    noise = GaussianNoise(7)
    np.testing.assert_array_equal(noise.array((3,)), np.float32([0.1419704407453537, 0.05824071541428566,
                                                                  -0.864253044128418]))
    np.testing.assert_array_equal(noise.array((2, 2)), np.float32([[-2.6056809425354004, -1.0063663721084595],
                                                                    [0.6791142821311951, 0.07088442146778107]]))
    np.testing.assert_array_equal(GaussianNoise(-5).array((2,)), np.float32([1.0869834423065186, 0.3757283389568329]))


def test_many_beats_keep_every_other_as_the_ts_engine():
    np.testing.assert_array_equal(beats_in_window(np.arange(100, 200, 3), 100, 70, 20), np.arange(0, 70, 6))
    np.testing.assert_array_equal(beats_in_window(np.array([5, 60, 75]), 50, 70, 20), [10, 25])


def test_silence_row_pads_the_last_window():
    audio = np.ones((3, 73), np.float32)
    padded = pad_song(audio, 5, np.full(73, -7.0, np.float32))
    np.testing.assert_array_equal(padded[:3], 1.0)
    np.testing.assert_array_equal(padded[3:], -7.0)
    np.testing.assert_array_equal(pad_song(audio, 4, None)[3], 0.0)


REFERENCE_SCRIPT = Path(__file__).resolve().parents[2] / "bench" / "reference_generate.py"


@pytest.mark.skipif(not REFERENCE_SCRIPT.is_file(), reason="bench/reference_generate.py (the TS engine's twin) absent")
def test_same_dance_as_the_bench_reference_engine(model):
    spec = importlib.util.spec_from_file_location("reference_generate", REFERENCE_SCRIPT)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    audio, beats = song(230)
    theirs, *_ = bench.ReferenceEngine(model.folder).generate(audio, beats / 10.0, seed=9)
    ours = model.dance(audio, beats, noise_seed=9)
    np.testing.assert_allclose(ours.positions, theirs, atol=1e-4)


@pytest.mark.skipif(not REFERENCE_SCRIPT.is_file(), reason="bench/reference_generate.py (the TS engine's twin) absent")
def test_key_stride_gives_rps_every_other_key_as_the_bench_reference(tmp_path):
    """spec.json keyStride 2: RPS gets every other beat pose after the seed (BPS still reads
    every beat), the same dance as the engine's twin, and not the dance with every key."""
    folder = write_tiny_export(tmp_path / "export")
    spec_path = folder / "spec.json"
    spec = json.loads(spec_path.read_text())
    spec["keyStride"] = 2
    spec_path.write_text(json.dumps(spec))
    strided = DanceModel(folder)
    assert strided.key_stride == 2
    spec_ref = importlib.util.spec_from_file_location("reference_generate", REFERENCE_SCRIPT)
    bench = importlib.util.module_from_spec(spec_ref)
    spec_ref.loader.exec_module(bench)
    audio, beats = song(230)
    theirs, *_ = bench.ReferenceEngine(folder).generate(audio, beats / 10.0, seed=9)
    ours = strided.dance(audio, beats, noise_seed=9)
    np.testing.assert_allclose(ours.positions, theirs, atol=1e-4)
    every = DanceModel(write_tiny_export(tmp_path / "plain")).dance(audio, beats, noise_seed=9)
    assert np.abs(every.positions - ours.positions).max() > 1e-3
    spec["keyStride"] = 0
    spec_path.write_text(json.dumps(spec))
    with pytest.raises(ValueError, match="keyStride"):
        DanceModel(folder)
