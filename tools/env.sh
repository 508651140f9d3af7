# Source me: the runtime environment of the built package (venv + install/ + ament index).
_GS_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
. "$_GS_ROOT/.venv/bin/activate"
case $- in *u*) _GS_U=1; set +u;; *) _GS_U=;; esac
COLCON_CURRENT_PREFIX="$_GS_ROOT/install" . "$_GS_ROOT/install/local_setup.sh"
[ -n "$_GS_U" ] && set -u
unset _GS_U
# The wheels make the venv an ament prefix without putting it on AMENT_PREFIX_PATH.
export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:+$AMENT_PREFIX_PATH:}$_GS_ROOT/.venv"
# Where `ros2 run gear_sim_ros EXE` looks; on PATH so that the executables run by name here.
export PATH="$_GS_ROOT/install/gear_sim_ros/lib/gear_sim_ros:$PATH"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$_GS_ROOT/build/numba_cache}"
unset _GS_ROOT
