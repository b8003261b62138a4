#!/usr/bin/env bash
# Run a command while every core is kept busy by another process: the graph tests must pass on a
# loaded machine (issue 17), and this is how that is shown.
#
#   tools/under_load.sh [-n N] COMMAND [ARGS...]
#
# N busy processes (default: the number of cores, `nproc`) spin for as long as COMMAND runs; they
# are stopped by their process ids when it ends, however it ends. The exit status is COMMAND's.
# Example (each ROS test inside `tools/isolated`, its own network and /dev/shm):
#   tools/under_load.sh tools/isolated bash -c '. tools/env.sh && python -m pytest -q tests/test_protocol.py'
set -u
n=$(nproc)
if [ "${1:-}" = "-n" ]; then
  n=${2:?-n needs a number}
  shift 2
fi
if [ $# -eq 0 ]; then
  echo "usage: $0 [-n N] COMMAND [ARGS...]" >&2
  exit 2
fi
pids=()
stop_busy() {
  [ ${#pids[@]} -gt 0 ] || return 0
  kill "${pids[@]}" 2>/dev/null
  wait "${pids[@]}" 2>/dev/null
  pids=()
}
trap stop_busy EXIT
trap 'exit 130' INT TERM HUP
for _ in $(seq "$n"); do
  python3 -c 'while True: pass' &
  pids+=($!)
done
echo "under_load: $n busy processes (${pids[*]}) while: $*" >&2
"$@"
status=$?
stop_busy
echo "under_load: exit status $status" >&2
exit $status
