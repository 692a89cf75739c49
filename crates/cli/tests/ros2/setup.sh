#!/usr/bin/env bash
# Set-up of the ROS 2 bag tests (crates/cli/tests/bags.rs): a virtual environment with the
# pinned Python readers of requirements.txt. .ci/run calls this; run it by hand to make the
# tests run rather than skip outside CI.
set -euo pipefail
cd "$(dirname "$0")"
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import rosbags, mcap" 2>/dev/null; then
  echo "== installing rosbags and mcap (Python, pinned) into crates/cli/tests/ros2/.venv"
  python3 -m venv .venv
  .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt
fi
