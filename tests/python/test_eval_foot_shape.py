"""Foot shaping (eval/foot_shape.py), the engine's twin: on hand-made feet, on measured
ranges, and inside the generation reference and the bench's reference engine."""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from danceanyway.data import skeleton as canon
from danceanyway.eval import foot_shape as FS
from danceanyway.eval.features import joint_index, world_positions
from danceanyway.eval.generate import DanceModel
from eval_fixtures import write_tiny_export

REFERENCE_SCRIPT = Path(__file__).resolve().parents[2] / "bench" / "reference_generate.py"
SHAPE = FS.FootShape((104.0, 150.0), 43.0)
CHILDREN = [j for j, p in enumerate(canon.PARENTS) if p >= 0]
LENGTHS = np.full(len(CHILDREN), 0.2)
FEET = FS.foot_bones(canon.JOINT_NAMES, CHILDREN, LENGTHS)


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def angle(a, b):
    return np.degrees(np.arccos(np.clip((unit(a) * unit(b)).sum(-1), -1, 1)))


def pose_with(shin, heel, toe):
    poses = np.tile(np.array([0.0, -1.0, 0.0], np.float32), (1, len(CHILDREN), 1))
    f = FEET[0]
    poses[0, f.shin], poses[0, f.heel], poses[0, f.toe] = unit(shin), unit(heel), unit(toe)
    return poses


def test_a_stick_foot_opens_to_the_least_angle_keeping_its_reach():
    p = pose_with([1, 0, 0], [0.02, -1, -0.1], [0, -1, 0.15])  # shin sideways: the ankle limit is not reached
    f = FEET[0]
    reach = unit(p[0, f.heel] * f.heel_length_m + p[0, f.toe] * f.toe_length_m)
    out = FS.shape_feet(p, FEET, SHAPE)
    assert angle(out[0, f.heel], out[0, f.toe]) == pytest.approx(104.0, abs=1e-3)
    new_reach = unit(out[0, f.heel] * f.heel_length_m + out[0, f.toe] * f.toe_length_m)
    assert angle(reach, new_reach) < 1e-3
    np.testing.assert_allclose(np.linalg.norm(out[0, [f.heel, f.toe]], axis=-1), 1.0, atol=1e-6)


def test_a_foot_in_shape_is_left_exactly_and_a_bent_ankle_turns_the_foot_rigidly():
    flat = pose_with([0, -1, 0], [0, -0.7, -0.7], [0, -0.1, 1])
    out = FS.shape_feet(flat, FEET, SHAPE)
    f = FEET[0]
    assert np.array_equal(out[0, [f.shin, f.heel, f.toe]], flat[0, [f.shin, f.heel, f.toe]])
    pointed = pose_with([0, -1, 0], [0, 0.3, -0.95], [0, -0.98, 0.2])
    before = angle(pointed[0, f.heel], pointed[0, f.toe])
    out = FS.shape_feet(pointed, FEET, SHAPE)
    assert angle(out[0, f.shin], out[0, f.toe]) == pytest.approx(43.0, abs=1e-3)
    assert angle(out[0, f.heel], out[0, f.toe]) == pytest.approx(before, abs=1e-3)


def test_measure_takes_the_percentiles_and_the_spec_round_trips():
    rng = np.random.default_rng(0)
    poses = unit(rng.normal(size=(400, len(CHILDREN), 3))).astype(np.float32)
    shape = FS.measure([poses[:200], poses[200:]], FEET)
    angles = np.concatenate([angle(poses[:, f.heel], poses[:, f.toe]) for f in FEET])
    assert shape.foot_angle_deg[0] == pytest.approx(np.percentile(angles, 0.5), abs=1e-3)
    assert shape.foot_angle_deg[1] == pytest.approx(np.percentile(angles, 99.5), abs=1e-3)
    back = FS.FootShape.from_spec({"footShape": shape.to_dict("test")})
    assert back.foot_angle_deg == pytest.approx(shape.foot_angle_deg, abs=0.01)
    assert FS.FootShape.from_spec({}) is None
    with pytest.raises(ValueError, match="footAngleDeg"):
        FS.FootShape.from_spec({"footShape": {"footAngleDeg": [150, 100], "minShinSoleDeg": 40}})


@pytest.fixture(scope="module")
def shaped_folder(tmp_path_factory):
    folder = write_tiny_export(tmp_path_factory.mktemp("export"))
    spec = json.loads((folder / "spec.json").read_text())
    spec["footShape"] = SHAPE.to_dict("test")
    (folder / "spec.json").write_text(json.dumps(spec))
    return folder


def test_generation_keeps_feet_in_shape_and_matches_the_bench_reference(shaped_folder):
    model = DanceModel(shaped_folder)
    rng = np.random.default_rng(1)
    audio, beats = rng.normal(size=(173, 73)).astype(np.float32), np.arange(2, 173, 6)
    dance = model.generate(audio, beats, noise_seed=3)
    for f in model.feet:
        a = angle(dance.poses[:, f.heel], dance.poses[:, f.toe])
        assert a.min() >= 104.0 - 1e-2 and a.max() <= 150.0 + 1e-2
        assert angle(dance.poses[:, f.shin], dance.poses[:, f.toe]).min() >= 43.0 - 1e-2
    spec = importlib.util.spec_from_file_location("reference_generate", REFERENCE_SCRIPT)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    theirs, *_ = bench.ReferenceEngine(shaped_folder).generate(audio, beats / 10.0, seed=3)
    ours = world_positions(dance.poses, dance.root, model.bone_lengths_m)
    np.testing.assert_allclose(ours, theirs, atol=1e-4)
    assert np.isfinite(ours[:, joint_index("left_toe")]).all()
