#!/usr/bin/env bash
# Make ./.venv with everything the project needs (idempotent: redone when pyproject.toml changes).
#
# torch goes in first, at its pinned version, so that the extras do not pull another build.
# Which build that is depends on where pip looks: from the plain package index on Linux,
# torch==2.13.0 is the CUDA build (several GB); the CI machines keep a CPU wheel where pip finds
# it. To get the CPU-only build elsewhere, point pip at PyTorch's CPU wheel index:
#   TORCH_INDEX_URL=https://download.pytorch.org/whl/cpu bash scripts/bootstrap.sh
set -euo pipefail
cd "$(dirname "$0")/.."
stamp=".venv/.bootstrapped"
want="$(sha256sum pyproject.toml | cut -d' ' -f1)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  exit 0
fi
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
if [ -n "${TORCH_INDEX_URL:-}" ]; then
  .venv/bin/python -m pip install --quiet --index-url "$TORCH_INDEX_URL" torch==2.13.0
else
  .venv/bin/python -m pip install --quiet torch==2.13.0
fi
.venv/bin/python -m pip install --quiet -e ".[train,dev,validation]"
echo "$want" > "$stamp"
