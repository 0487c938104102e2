#!/usr/bin/env bash
# shellcheck shell=bash
# The set-up steps of scripts/lib/bootstrap.sh, run as a process of their own so that
# errexit holds inside them whatever the context of the caller's `source` (bash ignores
# set -e in a subshell on the left of && or || or in an if condition). Exit 0 when .venv
# and ros2_ws/install are ready, 2 with a message on stderr otherwise.
#
#   1. Python: a system ROS 2 Jazzy that is already sourced (ROS_DISTRO=jazzy and rclpy
#      importable) is used as it is, with a .venv that sees its site-packages for the extra
#      pure-Python dependencies; otherwise .venv is made from PyPI wheels
#      (requirements.txt, plus requirements-py311.lock as constraints on CPython 3.11).
#   2. colcon: ros2_ws is built with --symlink-install, so editing a .py file needs no
#      rebuild; a rebuild happens only when a package's build inputs change.
#
# Each step writes a stamp (a hash of its inputs) only after it succeeded; a second call
# with nothing changed does no install and no build.
set -euo pipefail

SSM_ROOT="${SSM_ROOT:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
SSM_VENV="${SSM_VENV:-$SSM_ROOT/.venv}"
SSM_WS="$SSM_ROOT/ros2_ws"
export PATH="$SSM_VENV/bin:$PATH"
export VIRTUAL_ENV="$SSM_VENV"

_ssm_log() { printf '[ssm-setup] %s\n' "$*" >&2; }
_ssm_die() { printf '[ssm-setup] error: %s\n' "$*" >&2; exit 2; }
trap 'rc=$?; [[ $rc -eq 0 || $rc -eq 2 ]] || _ssm_log "error: a set-up step failed (exit $rc): $BASH_COMMAND"; exit $(( rc ? 2 : 0 ))' EXIT

_ssm_hash() { # hash of the given files' paths and contents
  sha256sum "$@" 2>/dev/null | sha256sum | cut -d' ' -f1
}

_ssm_pick_python() { # sets SSM_PY, SSM_PY_VERSION (major.minor) and SSM_SYSTEM_ROS
  # one interpreter start per candidate (a pyenv shim costs ~0.1 CPU s each)
  if [[ "${ROS_DISTRO:-}" == "jazzy" ]] &&
     SSM_PY_VERSION=$(python3 -c 'import rclpy, sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null); then
    SSM_SYSTEM_ROS=1 SSM_PY=python3
    return
  fi
  SSM_SYSTEM_ROS=0
  local cand
  for cand in "${SSM_PYTHON:-}" python3.11 python3.12 python3.10 python3; do
    [[ -n "$cand" ]] || continue
    if command -v "$cand" >/dev/null 2>&1 &&
       SSM_PY_VERSION=$("$cand" -c 'import sys; v = sys.version_info[:2]; print("%d.%d" % v); sys.exit(0 if (3,10) <= v <= (3,12) else 1)' 2>/dev/null); then
      SSM_PY="$cand"; return
    fi
  done
  _ssm_die "no Python 3.10-3.12 found (the ROS 2 Jazzy wheels exist only for these); set SSM_PYTHON=/path/to/python3.11"
}

_ssm_venv_version() { # major.minor of the Python $SSM_VENV was made with (pyvenv.cfg), or ''
  local line
  [[ -f "$SSM_VENV/pyvenv.cfg" ]] || return 0
  while IFS= read -r line; do
    if [[ "$line" =~ ^version[[:space:]]*=[[:space:]]*([0-9]+\.[0-9]+) ]]; then
      printf '%s' "${BASH_REMATCH[1]}"
      return 0
    fi
  done < "$SSM_VENV/pyvenv.cfg"
}

_ssm_venv() {
  local py stamp want reqs
  reqs="$(_ssm_hash "$SSM_ROOT/requirements.txt" "$SSM_ROOT/requirements-py311.lock")"
  stamp="$SSM_VENV/.ssm-requirements"
  # Ready without starting any Python (a pyenv shim costs ~0.1 CPU s, half of every
  # command's set-up): no SSM_PYTHON or system ROS 2 asked for, and the venv, whose
  # interpreter still runs, was made for these requirements with the Python version it has.
  # (A venv is then kept when python3.11 on PATH changes; SSM_PYTHON=... picks anew.)
  if [[ -z "${SSM_PYTHON:-}" && "${ROS_DISTRO:-}" != "jazzy" && -x "$SSM_VENV/bin/python" &&
        -f "$stamp" && "$(cat "$stamp")" == "$reqs-sys0-$(_ssm_venv_version)" ]]; then
    return
  fi
  _ssm_pick_python
  py="$SSM_PY"
  want="$reqs-sys${SSM_SYSTEM_ROS}-${SSM_PY_VERSION}"
  if [[ -x "$SSM_VENV/bin/python" && -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
    return
  fi
  _ssm_log "creating/refreshing $SSM_VENV (first run, or requirements changed)"
  if [[ "$SSM_SYSTEM_ROS" == 1 ]]; then
    "$py" -m venv --system-site-packages "$SSM_VENV"
    "$SSM_VENV/bin/python" -m pip install -q --disable-pip-version-check \
      mcap rosbags pytest hypothesis matplotlib opencv-python-headless numpy PyYAML
  else
    "$py" -m venv "$SSM_VENV"
    local constraints=()
    if [[ "$("$SSM_VENV/bin/python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')" == "3.11" ]]; then
      constraints=(-c "$SSM_ROOT/requirements-py311.lock")
    fi
    "$SSM_VENV/bin/python" -m pip install -q --disable-pip-version-check \
      -r "$SSM_ROOT/requirements.txt" "${constraints[@]}"
  fi
  echo "$want" > "$stamp"
}

_ssm_colcon() {
  ( cd "$SSM_WS" && "$SSM_VENV/bin/colcon" build --symlink-install \
      --event-handlers console_cohesion- summary- status- \
      > "$SSM_WS/colcon-build.log" 2>&1 )
}

_ssm_build() {
  # Build inputs: every file of the packages except Python modules (symlinked) and caches.
  local files stamp want
  files=$(cd "$SSM_WS/src" && find . -type f ! -name '*.py' ! -name "*.so" ! -path '*/__pycache__/*' ! -path '*.egg-info*' | LC_ALL=C sort)
  want=$(cd "$SSM_WS/src" && { echo "$files"; echo "$files" | xargs -r sha256sum; find . -name '*.py' ! -path '*/__pycache__/*' | LC_ALL=C sort; } | sha256sum | cut -d' ' -f1)
  stamp="$SSM_WS/install/.ssm-build"
  if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" && -f "$SSM_WS/install/setup.bash" ]]; then
    return
  fi
  _ssm_log "building ros2_ws with colcon (build inputs changed)"
  _ssm_colcon || {
    # A build dir made before files moved between packages holds symlinks to files that no
    # longer exist (colcon then fails with "can't copy ... doesn't exist"): clean once, retry.
    _ssm_log "colcon build failed; cleaning ros2_ws/build and ros2_ws/install once and retrying"
    rm -rf "$SSM_WS/build" "$SSM_WS/install"
    _ssm_colcon
  } || {
    tail -n 40 "$SSM_WS/colcon-build.log" >&2
    _ssm_die "colcon build failed; full log in ros2_ws/colcon-build.log"
  }
  echo "$want" > "$stamp"
}

# One set-up at a time per checkout: parallel calls (two shells, a test and a run) wait
# here instead of rebuilding the same workspace under each other's feet.
exec 9>"$SSM_ROOT/.ssm-setup.lock"
flock 9
_ssm_venv
_ssm_build
