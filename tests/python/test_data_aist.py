"""AIST++ loader, COCO-17 mapping and official splits on a tiny synthetic AIST++ root."""
import json
import pickle

import numpy as np
import pytest

from danceanyway.data import aist
from danceanyway.data.build import AugmentConfig, BuildConfig, build
from danceanyway.data.checks import side_check
from danceanyway.data.skeleton import JOINT_NAMES
from danceanyway.data.source import SkippedSequence
from danceanyway.data.windows import load_windows
from data_synth import cache_features, write_aist_dataset

NAMES = {"gBR_sBM_cAll_d04_mBR0_ch01": 900, "gPO_sBM_cAll_d10_mPO1_ch02": 900, "gBR_sFM_cAll_d05_mBR2_ch03": 900,
         "gPO_sFM_cAll_d11_mPO3_ch04": 900, "gBR_sBM_cAll_d06_mBR4_ch05": 900}
IDX = {n: i for i, n in enumerate(JOINT_NAMES)}


def test_music_id_and_genre():
    assert aist.music_id("gBR_sBM_cAll_d04_mBR0_ch01") == "mBR0"
    assert aist.genre_of("gJS_sFM_cAll_d02_mJS3_ch05") == "JS"


def test_coco_mapping_fills_spine_hands_and_feet(tmp_path):
    write_aist_dataset(tmp_path, {"gBR_sBM_cAll_d04_mBR0_ch01": 120})
    seq = aist.load_aist_sequence(tmp_path / "keypoints3d" / "gBR_sBM_cAll_d04_mBR0_ch01.pkl", tmp_path / "music")
    with (tmp_path / "keypoints3d" / "gBR_sBM_cAll_d04_mBR0_ch01.pkl").open("rb") as stream:
        coco = pickle.load(stream)["keypoints3d_optim"]  # the optimized key wins
    p = seq.positions_cm
    assert p.shape == (120, 23, 3) and seq.fps == 60.0 and seq.genre == "BR" and seq.song_offset_seconds == 0
    np.testing.assert_allclose(p[:, IDX["left_shoulder"]], coco[:, 5])
    np.testing.assert_allclose(p[:, IDX["right_ankle"]], coco[:, 16])
    np.testing.assert_allclose(p[:, IDX["head_a"]], coco[:, 4])  # right ear
    mid_hip, mid_sh = coco[:, 11:13].mean(axis=1), coco[:, 5:7].mean(axis=1)
    np.testing.assert_allclose(p[:, IDX["spine"]], mid_hip + 0.32 * (mid_sh - mid_hip))
    np.testing.assert_allclose(p[:, IDX["left_hand"]], coco[:, 9])
    np.testing.assert_allclose(p[:, IDX["right_wrist"]], coco[:, 8] + 0.44 * (coco[:, 10] - coco[:, 8]))
    assert (p[:, IDX["left_toe"], 1] < p[:, IDX["left_ankle"], 1]).all()
    check = side_check(p / 100)  # the filled-in toes point where the body faces
    assert check["toeForward"] == 1.0 and check["hipsAgree"] == 1.0


def test_bad_aist_files_are_skipped(tmp_path):
    write_aist_dataset(tmp_path, {"gBR_sBM_cAll_d04_mBR0_ch01": 60})
    pkl = tmp_path / "keypoints3d" / "gBR_sBM_cAll_d04_mBR0_ch01.pkl"
    with pkl.open("wb") as stream:
        pickle.dump({"smpl_poses": np.zeros((3, 72))}, stream)
    with pytest.raises(SkippedSequence, match="neither keypoints3d_optim nor keypoints3d"):
        aist.load_aist_sequence(pkl, tmp_path / "music")
    with pkl.open("wb") as stream:
        pickle.dump({"keypoints3d": np.full((10, 17, 3), np.nan)}, stream)
    with pytest.raises(SkippedSequence, match="non-finite"):
        aist.load_aist_sequence(pkl, tmp_path / "music")
    with pkl.open("wb") as stream:
        pickle.dump({"keypoints3d": np.zeros((10, 17, 3))}, stream)
    (tmp_path / "music" / "mBR0.wav").unlink()
    with pytest.raises(SkippedSequence, match="missing song mBR0.wav"):
        aist.load_aist_sequence(pkl, tmp_path / "music")


def test_build_uses_official_splits_minus_ignore_list(tmp_path):
    root = tmp_path / "aist"
    write_aist_dataset(root, NAMES, ignored=("gPO_sBM_cAll_d10_mPO1_ch02",))
    for name in NAMES:
        cache_features(tmp_path / "fc", root / "music" / f"{aist.music_id(name)}.wav", 20.0)
    out = build(BuildConfig(data=root, out=tmp_path / "out", feature_cache=tmp_path / "fc",
                            augment=AugmentConfig(mirror=False)), progress=False)
    splits = json.loads((out / "splits.json").read_text())
    names = list(NAMES)
    assert splits["train"] == sorted([names[0], names[2]]) and splits["val"] == [names[3]]
    assert splits["test"] == [names[4]]
    report = json.loads((out / "report.json").read_text())
    assert report["format"] == "aist++"
    assert {s["name"]: s["reason"] for s in report["skipped"]}["gPO_sBM_cAll_d10_mPO1_ch02"].startswith("not in any")
    train = load_windows(out, "train")
    assert train["poses"].shape[1:] == (70, 22, 3) and len(train["poses"]) == 2 * 9  # 150 frames: starts 0..80
