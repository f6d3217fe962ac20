#!/usr/bin/env bash
# Idempotent set-up on a fresh Debian 12 / Ubuntu 24.04 with python3: creates .venv,
# installs the pinned dependencies and every package under src/ (editable).
# Where ROS 2 Jazzy is sourced, the venv sees its rclpy (--system-site-packages), and the
# colcon path works as well: cd ros2_ws && colcon build --symlink-install
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}

if ! "$PY" -m venv --help >/dev/null 2>&1 || ! "$PY" -c 'import ensurepip' >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "setup: installing python3-venv with apt-get"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv python3-pip >/dev/null
  else
    echo "setup: '$PY -m venv' is unavailable; install python3-venv (sudo apt-get install python3-venv)" >&2
    exit 1
  fi
fi

venv_args=()
system_site=false
if [ -n "${ROS_DISTRO:-}" ]; then venv_args+=(--system-site-packages); system_site=true; fi
# A venv made with ROS 2 sourced sees the system's packages (rclpy's dependencies, launch_testing);
# one made without does not. When that changed (ROS 2 sourced now and not then, or the reverse),
# make the venv again rather than run the other backend's set-up.
if [ -f .venv/pyvenv.cfg ] && ! grep -qx "include-system-site-packages = $system_site" .venv/pyvenv.cfg; then
  echo "setup: ROS 2 is $([ "$system_site" = true ] && echo now || echo no longer) sourced; making .venv again"
  rm -rf .venv
fi
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv "${venv_args[@]}" .venv
fi
stamp=.venv/.setup-stamp
want=$(cat requirements.txt src/*/setup.py | sha256sum | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  echo "setup: .venv is up to date"
  exit 0
fi
.venv/bin/python -m pip install -q --upgrade pip 'setuptools>=68,<80' wheel
.venv/bin/python -m pip install -q -r requirements.txt
.venv/bin/python -m pip install -q --no-deps \
  -e src/ros_param_file -e src/rclpy_cyclonedds -e src/rov_msgs_py -e src/rov_model \
  -e src/rov_scenario -e src/rov_sim -e src/rov_driver -e src/rov_control -e src/rov_fdd \
  -e src/rov_bringup -e src/rov_eval
.venv/bin/python -m pip check >/dev/null || { .venv/bin/python -m pip check; exit 1; }
echo "$want" > "$stamp"
echo "setup: done (.venv ready)"
