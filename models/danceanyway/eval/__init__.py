"""Evaluation suite: the paper's Table 1 metrics on our skeleton, baselines and extra tests.

Entry point: `python -m danceanyway.eval.run` (`npm run eval`). Modules:
features (kinetic + geometric motion features), metrics (FID, diversity, BAS, PFC),
generate (the ONNX whole-song generation reference), baselines, extras (tempo, seeds,
window joins, 2D keypoints), sequences (dataset and model folders), report (JSON and
the model card table).
"""
