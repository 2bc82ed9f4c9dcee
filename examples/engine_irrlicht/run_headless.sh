#!/bin/sh
# Runs a program under a private Xvfb server and stops the server afterwards:
#   run_headless.sh PROGRAM [ARGS...]
set -eu
fifo_dir=$(mktemp -d)
trap 'rm -rf "$fifo_dir"' EXIT
# -displayfd: the server picks a free display and writes its number to fd 3.
Xvfb -displayfd 3 -screen 0 640x480x24 -nolisten tcp 3>"$fifo_dir/display" 2>"$fifo_dir/xvfb.log" &
xvfb_pid=$!
trap 'kill "$xvfb_pid" 2>/dev/null || true; wait "$xvfb_pid" 2>/dev/null || true; rm -rf "$fifo_dir"' EXIT
i=0
while [ ! -s "$fifo_dir/display" ]; do
  i=$((i + 1))
  if [ "$i" -gt 200 ] || ! kill -0 "$xvfb_pid" 2>/dev/null; then
    echo "run_headless: Xvfb did not start" >&2
    cat "$fifo_dir/xvfb.log" >&2
    exit 1
  fi
  sleep 0.05
done
DISPLAY=":$(head -n 1 "$fifo_dir/display")"
export DISPLAY
"$@"
