#!/bin/bash
# The demo of `make demo`: the whole calibration job on a simulated da Vinci stereo endoscope session
# (scripts/handeye_demo --help says what it does; docs/simulation.md, "What the demo prints", what the numbers mean).
# Usage: scripts/demo.sh [HANDEYE_DEMO_OPTIONS]   (handeye_demo with its files in .ws/demo)
set -eo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
WS="$ROOT/.ws"
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  echo "usage: scripts/demo.sh [HANDEYE_DEMO_OPTIONS]: what make demo runs, handeye_demo --out-dir .ws/demo in the"
  echo "workspace .ws/ (built by make build). handeye_demo's options:"
  echo
fi
if [ ! -f "$WS/devel/setup.bash" ]; then
  echo "demo.sh: $WS/devel/setup.bash not found: build the workspace first (make build, or make demo)" >&2
  exit 1
fi
# devel/setup.bash does not survive `set -u`: source it before turning that on. It also reads the positional
# arguments (catkin's setup.sh takes options): source it without the demo's.
args=("$@")
set --
source "$WS/devel/setup.bash"
set -u
exec /usr/bin/python3 "$ROOT/scripts/handeye_demo" --out-dir "$WS/demo" "${args[@]}"
