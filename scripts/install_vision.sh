#!/usr/bin/env bash
# Install the image path (the `vision` extra) into a Python environment: the one documented step.
#
#   bash scripts/install_vision.sh [PYTHON]      # default PYTHON: python3 on PATH
#   bash scripts/install_vision.sh .venv/bin/python
#
# 1. torch, pinned to the CPU build (an unpinned `pip install torch` pulls a multi-GB CUDA
#    build). On a machine without a local CPU wheel, set SIMNET_TORCH to the requirement (or
#    wheel file) of your CPU build, e.g. SIMNET_TORCH="torch==2.13.0+cpu".
# 2. the extra itself: opencv-python-headless and a loose torch range (already satisfied).
# 3. mediapipe 0.10.14, the last release that ships its pose model inside the wheel, WITHOUT
#    its declared dependencies (they pull jax, jaxlib and opencv-contrib-python, ~1 GB, and a
#    second cv2 that clashes with opencv-python-headless), plus the four it really needs.
#    It then works beside numpy 2 and opencv-python-headless.
set -euo pipefail
PY="${1:-python3}"
cd "$(dirname "$0")/.."
"$PY" -m pip install -q "${SIMNET_TORCH:-torch==2.13.0}"
"$PY" -m pip install -q -e ".[vision]"
"$PY" -m pip install -q --no-deps "mediapipe==0.10.14"
# --no-warn-conflicts: pip would otherwise print an "ERROR ... mediapipe requires jax" about the
# dependencies deliberately left out above; it is harmless, and this keeps the install quiet.
"$PY" -m pip install -q --no-warn-conflicts absl-py attrs flatbuffers "protobuf>=4.25.3,<5"
"$PY" - <<'PY'
import cv2, mediapipe, numpy, torch
from mediapipe.python.solutions import pose  # the bundled model loads without a download
print(f"vision extra ready: torch {torch.__version__}, opencv {cv2.__version__}, "
      f"mediapipe {mediapipe.__version__}, numpy {numpy.__version__}")
PY
