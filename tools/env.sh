# Source this file (bash or sh) to get the environment the Makefile and ./edt use:
# the project's .venv, the venv prefix on AMENT_PREFIX_PATH (it holds the ROS message
# packages), then the colcon install/ overlay on top, and a repo-local numba cache.
_edt_root=$(cd "$(dirname "${BASH_SOURCE:-$0}")/.." && pwd)
if [ ! -x "$_edt_root/.venv/bin/python" ] || [ ! -f "$_edt_root/install/setup.sh" ]; then
  echo "edt: the workspace is not set up yet; run 'make build' (or 'make test') in $_edt_root first" >&2
  return 1 2>/dev/null || exit 1
fi
. "$_edt_root/.venv/bin/activate"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
COLCON_CURRENT_PREFIX="$_edt_root/install" . "$_edt_root/install/setup.sh"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$_edt_root/.cache/numba}"
unset _edt_root
