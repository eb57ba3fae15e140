#!/usr/bin/env bash
# The main job: train the DMTF policy on the built-in procedural benchmark (CPU default preset),
# then evaluate it. Sets up .venv and builds the native module on its own first; idempotent.
# Extra arguments go to `python -m dmtf.train` (try --help).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
source scripts/bootstrap.sh
exec python -m dmtf.train "$@"
