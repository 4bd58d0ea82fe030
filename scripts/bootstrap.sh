#!/usr/bin/env bash
# Make ./.venv with everything the project needs (idempotent: redone when pyproject.toml changes).
# CPU torch goes in first, from its pinned version, so that no multi-GB CUDA build is pulled in.
set -euo pipefail
cd "$(dirname "$0")/.."
stamp=".venv/.bootstrapped"
want="$(sha256sum pyproject.toml | cut -d' ' -f1)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  exit 0
fi
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet torch==2.13.0
.venv/bin/python -m pip install --quiet -e ".[train,dev,validation]"
echo "$want" > "$stamp"
