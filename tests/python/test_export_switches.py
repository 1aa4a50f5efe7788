"""export.switches: the tempo warp written into and taken out of an exported set's spec.json,
the graphs untouched; what the evaluation then reads."""
import json

import pytest

from danceanyway.eval import tempo_warp as TW
from danceanyway.export.switches import main as switches_main
from eval_fixtures import write_tiny_export


def test_the_tempo_warp_goes_into_a_set_and_out_again(tmp_path):
    folder = write_tiny_export(tmp_path / "set")
    graphs = {p.name: p.read_bytes() for p in folder.glob("*.onnx")}
    switches_main(["--tempo-warp", "--tempo-warp-bpm", "96", str(folder)])
    spec = json.loads((folder / "spec.json").read_text())
    assert TW.TempoWarpSpec.from_spec(spec) == TW.TempoWarpSpec(reference_bpm=96.0)
    assert spec["tempoWarp"]["features"] == "nearest" and spec["tempoWarp"]["readBack"] == "cubic"
    switches_main(["--tempo-warp", "--tempo-warp-read-back", "linear", str(folder)])
    assert TW.TempoWarpSpec.from_spec(json.loads((folder / "spec.json").read_text())).read_back == "linear"
    switches_main(["--no-tempo-warp", str(folder)])
    assert "tempoWarp" not in json.loads((folder / "spec.json").read_text())
    assert {p.name: p.read_bytes() for p in folder.glob("*.onnx")} == graphs
    with pytest.raises(SystemExit):
        switches_main([str(folder)])  # neither --tempo-warp nor --no-tempo-warp
    with pytest.raises(SystemExit, match="no exported set"):
        switches_main(["--tempo-warp", str(tmp_path / "nothing")])
