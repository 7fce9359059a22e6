#!/bin/bash
# The demo of `make demo`: a synthetic data set by the paper's protocol (Eqs. 25-26), every method with
# every refinement against the ground truth, then the default calibration (ATA + pose refinement) written
# as a result YAML.
set -eo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
WS="$ROOT/.ws"
# devel/setup.bash does not survive `set -u`: source it before turning that on.
source "$WS/devel/setup.bash"
set -u
OUT="$WS/demo"
mkdir -p "$OUT"
BIN="$WS/devel/lib/handeye_ata"

echo "== synthetic data: 10 poses, motion range 10 deg / 10 mm, noise 0.2 deg / 0.4 mm on robot and camera"
"$BIN/handeye_synth" --out "$OUT/samples.yaml" --truth "$OUT/truth.yaml" --poses 10 \
  --motion-rotation-deg 10 --motion-translation-mm 10 \
  --robot-noise-deg 0.2 --robot-noise-mm 0.4 --camera-noise-deg 0.2 --camera-noise-mm 0.4 --seed 7
echo
echo "== every method and refinement; rms_* = residual over samples, err_* = error against ground truth"
"$BIN/handeye_calibrate" --samples "$OUT/samples.yaml" --method all --refine all --ground-truth "$OUT/truth.yaml" \
  --sigma-robot-rotation-deg 0.2 --sigma-robot-translation-m 0.0004 \
  --sigma-camera-rotation-deg 0.2 --sigma-camera-translation-m 0.0004
echo
echo "== default calibration (ata + pose refinement)"
"$BIN/handeye_calibrate" --samples "$OUT/samples.yaml" --ground-truth "$OUT/truth.yaml" --output "$OUT/result.yaml" \
  --sigma-robot-rotation-deg 0.2 --sigma-robot-translation-m 0.0004 \
  --sigma-camera-rotation-deg 0.2 --sigma-camera-translation-m 0.0004
