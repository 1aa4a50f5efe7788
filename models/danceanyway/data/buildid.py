"""The build id: what the dataset depends on, hashed into its folder name."""
from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

from .features import file_sha256

# Paths that say where things live, not what is built: left out of the id (the input
# files' contents are hashed instead, so a fresh clone on another machine gets the same id).
_LOCATION_FIELDS = ("out", "feature_cache", "data", "music")


def _plain(value: object) -> object:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)
                if f.name not in _LOCATION_FIELDS}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def config_json(config: object) -> str:
    return json.dumps(_plain(config), sort_keys=True, indent=1)


def code_version() -> str:
    """Hash of this package's sources: changed code, new build."""
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def build_id(files: list[Path], config: object, feature_version: str) -> str:
    """16 hex digits over the input files' names and contents, config and code.

    Contents, not sizes and times: a copy of the data on another machine (other mtimes)
    gives the same id, so a fresh clone's `npm run dataset` names the model card's build.
    """
    digest = hashlib.sha256()
    for path in files:
        digest.update(f"{path.parent.name}/{path.name}:{file_sha256(path)}\n".encode())
    digest.update(config_json(config).encode())
    digest.update(code_version().encode())
    digest.update(feature_version.encode())
    return digest.hexdigest()[:16]
