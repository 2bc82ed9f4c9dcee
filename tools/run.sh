#!/usr/bin/env bash
# The main job: sets up, builds pelt's examples in Release, and runs the
# creature generator on the built-in default creature (arguments are passed
# through, e.g. tools/run.sh --out out/dog.glb).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
build=${PELT_BUILD_DIR:-build}/release
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPELT_BUILD_TESTS=OFF -DPELT_BUILD_EXAMPLES=ON >/dev/null
cmake --build "$build" -j "$(nproc)" >/dev/null
if [[ -x "$build/examples/pelt-creature/pelt-creature" ]]; then
  exec "$build/examples/pelt-creature/pelt-creature" "$@"
fi
exec "$build/examples/hello/hello" "$@"
