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
# numba's cache is invalidated by the timestamp of a kernel's own file only, not of the kernels
# it calls in other modules (a stale coupling kernel kept an edited electrodynamics kernel's old
# code): one cache folder per version of the core's sources.
_edt_core=$(cat "$_edt_root"/src/edt_sim_ros/edt_sim_ros/core/*.py 2>/dev/null | cksum | cut -d' ' -f1)
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$_edt_root/.cache/numba/$_edt_core}"
unset _edt_core
# the IRI and MSIS grids (environment.plasma: iri, environment.atmosphere: msis) are built once
# and cached: next to the numba cache, inside the checkout
export EDT_CACHE_DIR="${EDT_CACHE_DIR:-$_edt_root/.cache/environment}"
unset _edt_root
