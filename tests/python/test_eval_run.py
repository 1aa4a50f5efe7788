"""`python -m danceanyway.eval.run` end to end on a tiny dataset and tiny real ONNX exports."""
import json
import shutil

import numpy as np
import pytest

from danceanyway.eval.report import BEGIN, END, FIGURES, FIGURES_HEADING, write_card_section
from danceanyway.eval.run import main
from eval_fixtures import write_tiny_dataset, write_tiny_export


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("eval")
    dataset = write_tiny_dataset(root / "dataset")
    models = write_tiny_export(root / "models")
    shutil.copytree(models, root / "exports" / "cpu-no-rtc")
    broken = root / "runs" / "none-no-rand" / "rps"  # an ablation run whose checkpoint cannot be exported
    broken.mkdir(parents=True)
    (broken / "ckpt.pt").write_bytes(b"not a checkpoint")
    card = root / "MODEL_CARD.md"
    card.write_text("# Model card\n\nTraining notes stay as they are.\n")
    args = ["--dataset", str(dataset), "--models", str(models), "--exports", str(root / "exports"),
            "--runs", str(root / "runs"),
            "--songs", str(root / "songs"), "--features-cache", str(root / "features"),
            "--out", str(root / "results.json"), "--card", str(card),
            "--figures", str(root / "figures"), "--threads", "1"]
    main(args)
    first = card.read_text()
    main(args)  # a second run replaces the section instead of appending another
    return json.loads((root / "results.json").read_text()), first, card.read_text()


def test_table_has_every_row_and_notes_the_missing_ablations(run):
    results, _, _ = run
    rows = {r["name"]: r for r in results["table"]}
    assert list(rows) == ["Ground truth", "DanceAnyWay (full)", "− BPS", "− RTC", "− rand.",
                          "GT motion, wrong song", "Random training clips", "Still mean pose"]
    assert "not trained" in rows["− BPS"]["note"] and "no-bps" in rows["− BPS"]["note"]
    assert np.isfinite(rows["− RTC"]["fid_k"])
    for name in ("Ground truth", "DanceAnyWay (full)", "Still mean pose"):
        for key in ("fid_k", "fid_g", "div_k", "div_g", "bas", "pfc", "fid_k_2d", "div_k_2d", "bas_2d"):
            assert rows[name][key] is not None, (name, key)


def test_movement_of_every_scored_model_against_the_ground_truth(run):
    results, _, card = run
    movement = results["movement"]
    assert sorted(movement["models"]) == ["full", "no-rtc"]  # the models that were scored
    (waltz,) = movement["models"]["full"]  # the tiny dataset's songs are all "waltz"
    assert waltz["genre"] == "waltz" and waltz["songs"] == results["dataset"]["test"]
    truth_speed = waltz["truth"]["jointSpeed"]
    assert truth_speed > 0 and waltz["ratios"]["jointSpeed"] == waltz["generated"]["jointSpeed"] / truth_speed
    assert set(waltz["pass"]) == set(movement["measures"]) == set(movement["goals"])
    assert "| joint speed (root-relative) | 0.8–1.25× |" in card


def test_figures_are_written_and_linked_from_the_card(run):
    results, _, card = run
    figures = results["figures"]
    assert [p.split("/")[-1] for p in figures] == ["contact-te0.png", "joint-speed.png"]
    for p in figures:
        with open(p, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert "![contact-te0](figures/contact-te0.png)" in card  # relative to the card's folder
    assert "![joint-speed](figures/joint-speed.png)" in card
    # people look before they read: the pictures come before the tables, after the card's own text
    assert card.index("Training notes") < card.index(FIGURES_HEADING) < card.index(FIGURES[0]) < card.index(BEGIN)
    assert card.count(FIGURES[0]) == 1 and card.index("![joint-speed]") < card.index(FIGURES[1])


def test_an_ablation_run_that_fails_to_export_is_logged_not_fatal(run):
    rows = {r["name"]: r for r in run[0]["table"]}
    assert "could not be exported" in rows["− rand."]["note"]
    assert any(line.startswith("no-rand: export of run none-no-rand failed") for line in run[0]["provenance"]["log"])


def test_known_orderings_on_the_synthetic_data(run):
    rows = {r["name"]: r for r in run[0]["table"]}
    truth, still = rows["Ground truth"], rows["Still mean pose"]
    assert still["bas"] == 0.0 and still["pfc"] == 0.0  # no motion beats, no root acceleration
    assert still["fid_k"] > truth["fid_k"]  # a still pose is far from real kinetic statistics
    assert still["div_k"] < 1e-6  # all still clips have the same (zero) kinetic features
    assert truth["bas"] > rows["GT motion, wrong song"]["bas"]  # the synthetic dances sway on their beats


def test_extras_ran_and_tempo_shift_is_skipped_with_a_reason(run):
    extras = run[0]["extras"]
    songs = extras["tempoScaling"]["songs"]
    assert songs and all([r["factor"] for r in song["rows"]] == [0.8, 1.0, 1.25] for song in songs)
    # The synthetic songs are not audio SoX can read: each says it fell back to resampled features.
    assert all(song["stretch"].startswith("features") for song in songs)
    assert "tempo-jump" in extras["tempoShift"]["skipped"]
    assert extras["seeds"]["seeds"] == 5 and len(extras["seeds"]["bas"]) == 5
    assert "full" in run[0]["floor"]["models"] and run[0]["floor"]["groundTruth"]["nearFloorShare"] >= 0
    assert extras["windowJoins"]["withSeed"]["joins"] > 0


def test_silence_row_comes_from_the_ts_feature_cli_or_is_logged(run):
    log = run[0]["provenance"]["log"]
    silence = run[0]["provenance"]["silenceRow"]
    assert silence == "TS features of 3 s of zeros" or any("silence padding row" in line for line in log)


def test_card_section_is_written_once_between_markers(run):
    _, first, second = run
    assert "Training notes stay as they are." in second
    assert second.count(BEGIN) == 1 and second.count(END) == 1
    assert "| Ground truth |" in second and first.split(BEGIN)[0] == second.split(BEGIN)[0]


def test_card_section_replaces_only_its_markers(tmp_path):
    card = tmp_path / "card.md"
    card.write_text(f"top\n{BEGIN}\nold\n{END}\nbottom\n")
    write_card_section(card, "new")
    assert card.read_text() == f"top\n{BEGIN}\nnew\n{END}\nbottom\n"


def test_a_first_section_goes_before_the_cards_first_heading(tmp_path):
    card = tmp_path / "card.md"
    card.write_text("# Card\n\nintro\n\n## Data\n\ntext\n")
    write_card_section(card, "pictures", "## Look", FIGURES, first=True)
    assert card.read_text() == f"# Card\n\nintro\n\n## Look\n\n{FIGURES[0]}\npictures\n{FIGURES[1]}\n\n## Data\n\ntext\n"
    write_card_section(card, "new pictures", "## Look", FIGURES, first=True)
    assert card.read_text().count("## Look") == 1 and "new pictures" in card.read_text()


def test_missing_dataset_is_a_clear_error(tmp_path):
    with pytest.raises(SystemExit, match="eval: no dataset build at"):
        main(["--dataset", str(tmp_path / "nothing"), "--out", str(tmp_path / "r.json"), "--no-card"])


def test_val_split_scores_the_val_songs_and_leaves_the_card_alone(tmp_path):
    dataset = write_tiny_dataset(tmp_path / "dataset")
    models = write_tiny_export(tmp_path / "models")
    card = tmp_path / "MODEL_CARD.md"
    card.write_text("# Model card\n")
    main(["--dataset", str(dataset), "--models", str(models), "--exports", str(tmp_path / "none"),
          "--runs", str(tmp_path / "none"), "--songs", str(tmp_path / "songs"),
          "--features-cache", str(tmp_path / "features"), "--out", str(tmp_path / "val.json"),
          "--card", str(card), "--threads", "1", "--no-extras", "--split", "val"])
    results = json.loads((tmp_path / "val.json").read_text())
    assert results["dataset"]["split"] == "val" and results["dataset"]["test"] == ["va0"]
    assert "1 val songs" in results["provenance"]["data"]
    assert card.read_text() == "# Model card\n"
