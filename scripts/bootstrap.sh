#!/usr/bin/env bash
# Sets up everything the project needs, idempotently: a virtual environment in .venv with the
# Python dependencies, and the native module built in release mode (maturin develop --release).
# Sourced by scripts/train.sh and scripts/test.sh; safe to run again at any time.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

python_bin="${PYTHON:-python3}"
if ! "$python_bin" -c 'import sys; sys.exit(sys.version_info < (3, 10))' 2>/dev/null; then
  echo "avsim needs Python ≥ 3.10; '$python_bin' is $("$python_bin" --version 2>&1)" >&2
  exit 1
fi
command -v cargo >/dev/null || { echo "avsim needs Rust (cargo); install it from rustup.rs" >&2; exit 1; }

if [ ! -x .venv/bin/python ]; then
  echo "[bootstrap] creating .venv"
  "$python_bin" -m venv .venv
fi
# shellcheck disable=SC1091
source .venv/bin/activate

# Reinstall Python dependencies only when pyproject.toml changed.
mkdir -p .stamps
stamp=".stamps/deps-$(sha256sum pyproject.toml | cut -c1-16)"
if [ ! -f "$stamp" ]; then
  echo "[bootstrap] installing Python dependencies (torch is large: a few minutes the first time)"
  # No wheel cache: torch's CUDA wheels are several GB, and caching them doubles the disk needed.
  export PIP_NO_CACHE_DIR=1
  free_kb=$(df -Pk . | awk 'NR==2 {print $4}')
  if [ "${free_kb:-0}" -lt 8000000 ]; then
    echo "[bootstrap] warning: $((free_kb / 1024)) MB free here; torch and its dependencies need about 8 GB" >&2
  fi
  python -m pip install --quiet --upgrade pip
  python -m pip install --quiet "maturin>=1.7,<2"
  deps=$(python - <<'PY'
import tomllib
p = tomllib.load(open("pyproject.toml", "rb"))["project"]
extras = p.get("optional-dependencies", {})
print("\n".join(p["dependencies"] + extras.get("train", []) + extras.get("viz", []) + extras.get("test", [])))
PY
)
  # shellcheck disable=SC2086
  echo "$deps" | python -m pip install --quiet -r /dev/stdin
  rm -f .stamps/deps-*
  touch "$stamp"
fi

# Rebuild the native module only when its sources or build settings changed (a no-op
# `maturin develop` still costs seconds on every start).
sources=$( { find crates -name target -prune -o \( -name '*.rs' -o -name Cargo.toml \) -print | LC_ALL=C sort | xargs sha256sum
             sha256sum Cargo.toml Cargo.lock pyproject.toml .cargo/config.toml 2>/dev/null || true
             echo "RUSTFLAGS=${RUSTFLAGS-unset}"; } | sha256sum | cut -c1-16)
native_stamp=".stamps/native-$sources"
if [ -f "$native_stamp" ] && compgen -G "python/avsim/_native*.so" >/dev/null; then
  echo "[bootstrap] native module up to date"
else
  echo "[bootstrap] building the native module (maturin develop --release)"
  rm -f .stamps/native-*
  if ! maturin develop --release --quiet > .stamps/maturin.log 2>&1; then
    cat .stamps/maturin.log >&2
    echo "[bootstrap] the native module failed to build (log above)" >&2
    exit 1
  fi
  # maturin's pip step repeats what the dependency install above did: keep only its news.
  grep -vE '^(📦|🔗|🐍|⚠️ +Warning: .*patchelf|Looking in links|Ignoring .*markers|Requirement already satisfied)' \
    .stamps/maturin.log || true
fi
python -c "import avsim" || { echo "[bootstrap] avsim failed to import after the build" >&2; rm -f .stamps/native-*; exit 1; }
touch "$native_stamp"
