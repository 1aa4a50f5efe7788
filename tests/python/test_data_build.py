"""The whole build on a tiny synthetic Dance with Melody folder (with bad sequences)."""
import json
import os
import shutil
from dataclasses import replace

import numpy as np
import pytest

from danceanyway.data.build import AugmentConfig, BuildConfig, build, main
from danceanyway.data.features import frame_of
from danceanyway.data.features import FeatureCache, feature_code_version, read_feature_file, write_feature_file
from danceanyway.data.skeleton import forward_kinematics, mirror_positions, unit_bones
from danceanyway.data.windows import WindowConfig, load_windows
from data_synth import cache_features, write_dwm_sequence

GOOD = [("C", 2), ("C", 4), ("C", 6), ("R", 2), ("R", 3), ("W", 1), ("W", 3), ("W", 4), ("W", 5), ("T", 5)]
FRAMES, START = 400, 50  # 16 s at 25 fps → 160 frames at 10 fps; song offset 2 s


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("dwm")
    data, cache = root / "data", root / "features"
    for i, (genre, n) in enumerate(GOOD):
        folder = data / f"DANCE_{genre}_{n}"
        write_dwm_sequence(folder, FRAMES, START, phase=0.3 * i)
        cache_features(cache, folder / "audio.mp3", song_seconds=START / 25 + FRAMES / 25 + 3, seed=i)
    write_dwm_sequence(data / "DANCE_C_9", FRAMES, START, audio=False)  # motion only
    write_dwm_sequence(data / "DANCE_W_7", FRAMES, START)
    (data / "DANCE_W_7" / "skeletons.json").unlink()  # missing skeleton
    write_dwm_sequence(data / "DANCE_W_8", FRAMES, START)  # NaN
    raw = json.loads((data / "DANCE_W_8" / "skeletons.json").read_text())
    raw["center"][30][0] = float("nan")
    (data / "DANCE_W_8" / "skeletons.json").write_text(json.dumps(raw))
    write_dwm_sequence(data / "DANCE_W_9", 150, START)  # 60 frames at 10 fps: too short
    cache_features(cache, data / "DANCE_W_9" / "audio.mp3", 20.0)
    write_dwm_sequence(data / "DANCE_R_9", FRAMES, 2000)  # offset 80 s, song 10 s
    cache_features(cache, data / "DANCE_R_9" / "audio.mp3", 10.0)
    write_dwm_sequence(data / "DANCE_W_10", FRAMES, START)  # song present, features fail
    config = BuildConfig(data=data, out=root / "out", feature_cache=cache,
                         windows=WindowConfig(stride=10), augment=AugmentConfig(mirror=True))
    return config, build(config, progress=False)


def test_every_bad_sequence_is_skipped_with_its_reason(dataset):
    _, out = dataset
    report = json.loads((out / "report.json").read_text())
    reasons = {s["name"]: s["reason"] for s in report["skipped"]}
    assert "missing song" in reasons["DANCE_C_9"]
    assert reasons["DANCE_W_7"] == "missing skeletons.json"
    assert "non-finite" in reasons["DANCE_W_8"]
    assert "too short" in reasons["DANCE_W_9"]
    assert "past the song's end" in reasons["DANCE_R_9"]
    assert "feature extraction failed" in reasons["DANCE_W_10"]
    assert sorted(s["name"] for s in report["sequences"]) == sorted(f"DANCE_{g}_{n}" for g, n in GOOD)
    assert "DANCE_C_9: missing song" in (out / "report.md").read_text()


def test_splits_are_by_sequence_stratified_and_keep_test_out_of_train(dataset):
    _, out = dataset
    splits = json.loads((out / "splits.json").read_text())
    assert sorted(splits["train"] + splits["val"] + splits["test"]) == sorted(splits["sequences"])
    assert "DANCE_T_5" in splits["train"]  # the only tango
    test_genres = {splits["genres"][n] for n in splits["test"]}
    assert test_genres == {"C", "R", "W"}
    names = list(splits["sequences"])
    for split in ("train", "val", "test"):
        w = load_windows(out.parent, split)
        used = {names[i] for i in np.unique(w["seq_index"])}
        assert used == set(splits[split])
    train_seqs = set(np.unique(load_windows(out, "train")["seq_index"]))
    assert not train_seqs & {names.index(n) for n in splits["test"]}


def test_windows_follow_the_contract(dataset):
    config, out = dataset
    w = load_windows(out, "train")
    n = len(w["poses"])
    assert w["poses"].shape == (n, 70, 22, 3) and w["poses"].dtype == np.float32
    assert w["root_disp"].shape == (n, 70, 3) and (w["root_disp"][:, 0] == 0).all()
    assert w["audio"].shape == (n, 70, 73) and w["beat_frames"].shape == (n, 20)
    assert w["beat_frames"].dtype == np.int64 and w["mirrored"].dtype == bool
    np.testing.assert_allclose(np.linalg.norm(w["poses"], axis=-1), 1.0, atol=1e-5)
    assert w["mirrored"].sum() == n // 2  # train is mirrored; val/test are not
    assert not load_windows(out, "test")["mirrored"].any()
    # 160 frames, windows of 70 every 10 frames: starts 0..90 → 10 per sequence and variant
    assert set(w["start_frame"].tolist()) == set(range(0, 91, 10))


def test_audio_and_beats_are_aligned_with_the_song_offset(dataset):
    _, out = dataset
    w = load_windows(out, "test")
    first_row = int(frame_of(START / 25))  # 20
    np.testing.assert_array_equal(w["audio"][:, :, 0], first_row + w["start_frame"][:, None] + np.arange(70))
    song_beats = np.arange(0.25, START / 25 + FRAMES / 25 + 3, 0.5)
    for k in range(len(w["poses"])):
        dance_frames = frame_of(song_beats - START / 25) - w["start_frame"][k]
        expected = dance_frames[(dance_frames >= 0) & (dance_frames < 70)]
        assert w["beat_count"][k] == len(expected) == 14
        np.testing.assert_array_equal(w["beat_frames"][k, :14], expected)
        assert (w["beat_frames"][k, 14:] == 0).all()


def test_mirrored_windows_are_mirrored_poses_and_root(dataset):
    _, out = dataset
    w = load_windows(out, "train")
    seq_names = list(w["sequence_names"])
    seq = np.load(out / "sequences" / f"{seq_names[w['seq_index'][0]]}.npz")
    plain = np.flatnonzero((w["seq_index"] == w["seq_index"][0]) & ~w["mirrored"] & (w["start_frame"] == 30))[0]
    mirror = np.flatnonzero((w["seq_index"] == w["seq_index"][0]) & w["mirrored"] & (w["start_frame"] == 30))[0]
    np.testing.assert_allclose(w["poses"][plain], seq["poses"][30:100], atol=1e-6)
    np.testing.assert_allclose(w["root_start"][mirror], seq["root"][30] * [-1, 1, 1], atol=1e-6)
    np.testing.assert_allclose(w["root_disp"][mirror], w["root_disp"][plain] * [-1, 1, 1], atol=1e-6)
    # mirroring the bones equals the bones of the mirrored skeleton
    positions = forward_kinematics(w["poses"][plain].astype(np.float64), np.ones(22), np.zeros((70, 3)))
    np.testing.assert_allclose(unit_bones(mirror_positions(positions)), w["poses"][mirror], atol=1e-5)


def test_sequences_skeleton_stats_report_and_picture(dataset):
    _, out = dataset
    seq = np.load(out / "sequences" / "DANCE_W_1.npz")
    assert seq["poses"].shape == (160, 22, 3) and seq["root"].shape == (160, 3) and seq["audio"].shape == (160, 73)
    assert str(seq["genre"]) == "W" and str(seq["audio_path"]).endswith("DANCE_W_1/audio.mp3")
    skel = json.loads((out / "skeleton.json").read_text())
    upper_arm = skel["boneLengths"][skel["boneChildren"].index(4)]
    assert upper_arm == pytest.approx(np.linalg.norm([5, 17, 5]) / 100, rel=0.02)
    stats = json.loads((out / "stats.json").read_text())
    assert len(stats["feature"]["mean"]) == 73 and min(stats["feature"]["std"]) > 0
    report = json.loads((out / "report.json").read_text())
    assert report["leftRightCheck"]["namingConfirmed"] is True
    assert report["genres"]["W"]["sequences"] == 4 and report["genres"]["W"]["minutes"] == pytest.approx(4 * 16 / 60, abs=1e-3)
    html = (out / "report" / "skeleton_check.html").read_text()
    assert "left_toe" in html and "MIRRORED" in html and html.count("<svg") >= 9
    seeds = np.load(out / "seed_bank.npz")
    assert seeds["poses"].shape[1:] == (20, 22, 3) and set(seeds["start_frame"].tolist()) <= {0, 50}


def test_rebuilds_only_when_inputs_change(dataset, capsys):
    config, out = dataset
    stamp = (out / "report.json").stat().st_mtime_ns
    assert build(config, progress=False) == out
    assert (out / "report.json").stat().st_mtime_ns == stamp
    assert (out.parent / "latest").resolve() == out
    assert json.loads((out.parent / "latest.json").read_text())["build"] == out.name
    skel = config.data / "DANCE_W_1" / "skeletons.json"
    os.utime(skel, ns=(skel.stat().st_atime_ns, skel.stat().st_mtime_ns + 10**9))
    assert build(config, progress=False) == out  # a new mtime, the same bytes: the same build
    copy = config.data.parent / "elsewhere" / config.data.name
    shutil.copytree(config.data, copy)  # another machine's copy of the data: the same id
    assert build(replace(config, data=copy), progress=False) == out
    moved = json.loads(skel.read_text())
    moved["center"][0][0] += 0.5
    skel.write_text(json.dumps(moved))
    rebuilt = build(config, progress=False)
    assert rebuilt != out and (out.parent / "latest").resolve() == rebuilt
    assert main(["--data", str(config.data), "--out", str(config.out), "--feature-cache",
                 str(config.feature_cache), "--tempo", ""]) == 0
    assert "dataset up to date" in capsys.readouterr().err


def test_beats_beyond_twenty_are_truncated_and_counted(tmp_path):
    data, cache = tmp_path / "data", tmp_path / "features"
    for n in (1, 2):
        write_dwm_sequence(data / f"DANCE_W_{n}", 250, 0)
        cache_features(cache, data / f"DANCE_W_{n}" / "audio.mp3", 12.0)
    beats = np.arange(0.0, 12.0, 0.25)  # 4 per second: 28 in a 7 s window
    for n in (1, 2):
        entry = FeatureCache(cache).entry(data / f"DANCE_W_{n}" / "audio.mp3", feature_code_version())
        f = read_feature_file(entry)
        write_feature_file(entry, f.motion, beats, 12.0, 240.0)
    out = build(BuildConfig(data=data, out=tmp_path / "out", feature_cache=cache,
                            augment=AugmentConfig(mirror=False)), progress=False)
    report = json.loads((out / "report.json").read_text())
    total = sum(v["beatTruncatedWindows"] for v in report["windows"].values())
    w = load_windows(out, "train")
    assert total == len(w["poses"]) + len(load_windows(out, "test")["poses"]) > 0
    assert (w["beat_count"] == 20).all()
    np.testing.assert_array_equal(w["beat_frames"][0], frame_of(beats[:20]))  # the first 20 are kept
