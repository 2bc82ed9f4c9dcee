#!/usr/bin/env bash
# Installs what pelt's build, tests and tools need on Debian 12: idempotent,
# quiet when nothing is missing. Run as root (or with sudo available).
#   tools/setup.sh          packages for building, testing and running
#   tools/setup.sh --peers  also the optional benchmark peers (CGAL, Embree)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake ninja-build g++ clang libclang-rt-14-dev lld python3 pkg-config
          libglm-dev libtinygltf-dev libdraco-dev draco nlohmann-json3-dev libstb-dev
          libgtest-dev libbenchmark-dev libcgal-demo libassimp-dev assimp-testmodels nodejs chromium
          libirrlicht-dev xvfb xauth emscripten node-acorn)
if [[ "${1:-}" == "--peers" ]]; then
  packages+=(libcgal-dev libembree-dev libeigen3-dev libgmp-dev libmpfr-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "pelt setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq >/dev/null
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
if ! command -v npm >/dev/null 2>&1; then
  echo "pelt setup: npm is missing; installing Debian's npm" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq npm >/dev/null
fi

# npm tools (glTF validator, glTF Transform + Draco decoder, three.js,
# playwright-core) pinned by tools/package-lock.json.
stamp=tools/node_modules/.pelt-lock-stamp
if [[ ! -f "$stamp" ]] || ! cmp -s tools/package-lock.json "$stamp"; then
  echo "pelt setup: installing npm tools from tools/package-lock.json" >&2
  (cd tools && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  cp tools/package-lock.json "$stamp"
fi
