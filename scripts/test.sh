#!/usr/bin/env bash
# `npm test`: every test. TypeScript unit tests and browser tests (vitest), then Python tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh all
status=0
npx vitest run || status=$?
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider || status=$?
exit $status
