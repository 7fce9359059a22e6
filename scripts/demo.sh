#!/bin/bash
# The demo of `make demo`: the whole calibration job on a simulated da Vinci stereo endoscope session
# (scripts/handeye_demo --help says what it does; README "What the demo prints" what the numbers mean).
set -eo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
WS="$ROOT/.ws"
# devel/setup.bash does not survive `set -u`: source it before turning that on.
source "$WS/devel/setup.bash"
set -u
exec /usr/bin/python3 "$ROOT/scripts/handeye_demo" --out-dir "$WS/demo" "$@"
