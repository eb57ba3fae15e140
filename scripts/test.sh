#!/usr/bin/env bash
# The whole test suite: Rust (fmt, clippy, cargo test) then Python (ruff, pytest).
# Sets up .venv and builds the native module on its own first; idempotent.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
source scripts/bootstrap.sh

echo "[test] cargo fmt / clippy"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --quiet -- -D warnings

echo "[test] cargo test"
cargo test -p avsim --quiet

echo "[test] ruff"
ruff check python tests benchmarks
ruff format --check python tests benchmarks

echo "[test] pytest"
python -m pytest -q "$@"
