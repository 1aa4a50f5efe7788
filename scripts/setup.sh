#!/usr/bin/env bash
# Idempotent setup of what the tests need beyond node_modules: Debian's Chromium and the
# Python virtual environment. Quick when both are already there.
#   bash scripts/setup.sh            # both
#   bash scripts/setup.sh chromium   # only Chromium
#   bash scripts/setup.sh python     # only the venv
#   bash scripts/setup.sh sox        # only SoX (the dataset build's tempo augmentation)
set -euo pipefail
cd "$(dirname "$0")/.."
want="${1:-all}"

setup_chromium() {
  if [ -x /usr/bin/chromium ]; then return; fi
  echo "setup: installing Debian's chromium (apt-get)…"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >/dev/null
}

# SoX (with MP3 support): the dataset build's tempo augmentation time-stretches the songs
# (models/danceanyway/data/stretch.py), and its tests run it.
setup_sox() {
  if command -v sox >/dev/null && sox -h 2>/dev/null | grep -q 'AUDIO FILE FORMATS:.* mp3'; then return; fi
  echo "setup: installing SoX with MP3 support (apt-get)…"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq sox libsox-fmt-mp3 >/dev/null
}

setup_python() {
  local stamp=.venv/.requirements.sha256
  local want_hash
  want_hash=$(sha256sum models/requirements.txt | cut -d' ' -f1)
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want_hash" ] && [ -x .venv/bin/python ]; then return; fi
  echo "setup: creating the Python venv from models/requirements.txt (first run takes a few minutes)…"
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -r models/requirements.txt
  echo "$want_hash" > "$stamp"
}

# `.venv/bin/python -m danceanyway.…` from anywhere: put models/ on the venv's path.
link_python_package() {
  local site
  site=$(.venv/bin/python -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
  [ -f "$site/danceanyway.pth" ] || echo "$PWD/models" > "$site/danceanyway.pth"
}

case "$want" in
  all) setup_chromium; setup_sox; setup_python; link_python_package ;;
  chromium) setup_chromium ;;
  sox) setup_sox ;;
  python) setup_python; link_python_package ;;
  *) echo "usage: scripts/setup.sh [all|chromium|sox|python]" >&2; exit 2 ;;
esac
