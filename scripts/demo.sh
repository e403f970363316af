#!/usr/bin/env bash
# The main job (run by `make demo` after set-up).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
exec python scripts/demo.py
