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
