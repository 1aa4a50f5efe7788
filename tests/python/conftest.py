"""Puts the `models/` folder on sys.path so tests import the `danceanyway` package."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "models"))
