# shellcheck shell=bash
# Sourced by every command in scripts/, and by users (README): makes sure the Python
# environment and the colcon workspace are ready (scripts/lib/setup_env.sh, which says
# how), then leaves them sourced in the caller's shell: .venv on PATH, ros2_ws/install's
# setup.bash sourced. SSM_VENV=DIR (exported) puts the environment elsewhere.
#
# Sourcing this leaves the caller's shell options as they were (an interactive shell does
# not inherit errexit) and never exits the caller: a failed set-up prints why, leaves PATH
# and VIRTUAL_ENV as they were, and makes `source` return 2, which ends a script running
# under `set -e` with exit code 2.
# ($- and shopt, not "$(set +o)": a command substitution does not see errexit)
_ssm_caller_e=+e _ssm_caller_u=+u _ssm_caller_pipefail=+o
[[ $- == *e* ]] && _ssm_caller_e=-e
[[ $- == *u* ]] && _ssm_caller_u=-u
shopt -qo pipefail && _ssm_caller_pipefail=-o
set +e +u
_ssm_restore_opts() {
  set "$_ssm_caller_e" "$_ssm_caller_u" "$_ssm_caller_pipefail" pipefail
  unset _ssm_caller_e _ssm_caller_u _ssm_caller_pipefail _ssm_old_path _ssm_old_venv \
    _ssm_venv_dir _ssm_rc
  unset -f _ssm_restore_opts _ssm_fail
}
_ssm_fail() { # $1: what failed; PATH and VIRTUAL_ENV back to the caller's
  printf '[ssm-setup] %s: the environment is not ready\n' "$1" >&2
  PATH="$_ssm_old_path"
  if [[ -n "$_ssm_old_venv" ]]; then VIRTUAL_ENV="$_ssm_old_venv"; else unset VIRTUAL_ENV; fi
  _ssm_restore_opts
}

SSM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export SSM_ROOT
# kept out of SSM_VENV: a later source from another checkout must not reuse this one's
_ssm_venv_dir="${SSM_VENV:-$SSM_ROOT/.venv}"
_ssm_old_path="$PATH" _ssm_old_venv="${VIRTUAL_ENV:-}"

if ! SSM_VENV="$_ssm_venv_dir" "${BASH:-bash}" "$SSM_ROOT/scripts/lib/setup_env.sh"; then
  _ssm_fail 'set-up failed'
  return 2
fi
export PATH="$_ssm_venv_dir/bin:$PATH"
export VIRTUAL_ENV="$_ssm_venv_dir"
# shellcheck disable=SC1091
source "$SSM_ROOT/ros2_ws/install/setup.bash"
_ssm_rc=$?
if [[ $_ssm_rc -ne 0 ]]; then
  _ssm_fail "sourcing ros2_ws/install/setup.bash failed (exit $_ssm_rc)"
  return 2
fi
_ssm_restore_opts
