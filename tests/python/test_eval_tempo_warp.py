"""The evaluation's tempo warp (eval/tempo_warp.py, DanceModel.dance with spec.json
`tempoWarp`): the warp itself, and the warped dance equal to the bench reference engine's
(bench/reference_generate.py, itself checked against the TS engine in
tests/unit/generation/tempo-warp.test.ts)."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from danceanyway.eval import tempo_warp as TW
from danceanyway.eval.generate import DanceModel
from eval_fixtures import write_tiny_export

REFERENCE_SCRIPT = Path(__file__).resolve().parents[2] / "bench" / "reference_generate.py"
WARP = TW.TempoWarpSpec(reference_bpm=120.0)


def test_the_reference_tempo_is_the_identity_and_a_faster_song_is_stretched():
    same = TW.build(np.arange(3, 200, 5), 210, 10.0, WARP)
    assert same.identity and same.warped_frames == 210
    rows = np.random.default_rng(0).normal(size=(210, 4)).astype(np.float32)
    np.testing.assert_array_equal(TW.warp_rows(rows, same), rows)
    fast = TW.build(np.arange(2, 200, 4), 210, 10.0, WARP)  # 150 BPM: rate 1.25
    np.testing.assert_allclose(fast.beat_rates, 1.25)
    assert fast.warped_frames == int(np.ceil(209 * 1.25)) + 1
    np.testing.assert_array_equal(TW.warp_beat_frames(np.array([2, 6, 10]), fast), [3, 8, 13])


def test_a_missed_beat_keeps_the_tempo_and_rates_are_bounded():
    beats = np.delete(np.arange(0, 150, 5), 15)
    np.testing.assert_allclose(TW.build(beats, 160, 10.0, WARP).beat_rates, 1.0)
    assert TW.build(np.arange(0, 120, 2), 130, 10.0, WARP).beat_rates.max() == WARP.max_rate
    assert TW.build(np.arange(0, 120, 12), 130, 10.0, WARP).beat_rates.min() == WARP.min_rate


@pytest.fixture(scope="module")
def warped_folder(tmp_path_factory):
    folder = write_tiny_export(tmp_path_factory.mktemp("export"))
    spec = json.loads((folder / "spec.json").read_text())
    spec["tempoWarp"] = WARP.to_spec()
    (folder / "spec.json").write_text(json.dumps(spec))
    return folder


def test_the_warped_dance_matches_the_bench_reference(warped_folder):
    model = DanceModel(warped_folder)
    rng = np.random.default_rng(1)
    audio, beats = rng.normal(size=(173, 73)).astype(np.float32), np.arange(2, 173, 4)
    dance = model.dance(audio, beats, noise_seed=3)
    assert dance.positions.shape[0] == 173 and np.isfinite(dance.positions).all()
    spec = importlib.util.spec_from_file_location("reference_generate", REFERENCE_SCRIPT)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    theirs, *_ = bench.ReferenceEngine(warped_folder).generate(audio, beats / 10.0, seed=3)
    np.testing.assert_allclose(dance.positions, theirs, atol=1e-4)


def test_the_read_modes_and_a_spec_written_before_them():
    """features 'nearest' reads whole rows, readBack 'cubic' passes through the warped frames with
    weights summing to 1; a tempoWarp without the two fields is the first version's (linear)."""
    old = TW.TempoWarpSpec.from_spec({"tempoWarp": {k: v for k, v in WARP.to_spec().items()
                                                    if k not in ("features", "readBack")}})
    assert (old.features, old.read_back) == ("linear", "linear")
    assert TW.TempoWarpSpec.from_spec({"tempoWarp": WARP.to_spec()}) == WARP
    with pytest.raises(ValueError, match="readBack"):
        TW.TempoWarpSpec(read_back="quadratic")
    beats = np.arange(2, 200, 4)  # 150 BPM against 120: rate 1.25
    nearest = TW.build(beats, 210, 10.0, WARP)
    rows = np.random.default_rng(2).normal(size=(210, 3)).astype(np.float32)
    read = TW.warp_rows(rows, nearest)
    assert all(any(np.array_equal(r, x) for x in rows[max(0, i - 2):i + 2]) for i, r in
               ((int(j / 1.25), r) for j, r in enumerate(read)))
    idx, w = TW.read_back_taps(nearest)
    assert idx.shape == (210, 4)
    np.testing.assert_allclose(w.sum(1), 1.0, atol=1e-12)
    whole = np.flatnonzero(nearest.tau == np.floor(nearest.tau))
    np.testing.assert_array_equal(w[whole], np.tile([0.0, 1.0, 0.0, 0.0], (len(whole), 1)))
    linear = TW.build(beats, 210, 10.0, TW.TempoWarpSpec(reference_bpm=120.0, features="linear", read_back="linear"))
    assert TW.read_back_taps(linear)[0].shape == (210, 2)
    assert not any(np.array_equal(r, x) for r in TW.warp_rows(rows, linear)[1:4] for x in rows)
