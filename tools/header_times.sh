#!/usr/bin/env bash
# Compile cost per header: a translation unit that only includes the header,
# compiled at -O2 the way pelt's tests build (-fno-exceptions -fno-rtti).
# Prints CPU seconds (user + sys, the median of N runs; less sensitive to a
# busy machine than wall time), peak memory and preprocessed lines.
#   tools/header_times.sh [runs] [header...]   (default: 3 runs, the usual set)
#   PELT_INCLUDE=/other/checkout/include tools/header_times.sh   (measure another tree)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
shift || true
headers=("$@")
if ((${#headers[@]} == 0)); then
  headers=("<standard headers>" pelt/pelt.hpp pelt/core/config.hpp pelt/core/status.hpp pelt/core/memory.hpp
           pelt/core/context.hpp pelt/core/adapter.hpp pelt/core/mesh.hpp pelt/core/name.hpp pelt/core/image.hpp
           pelt/geometry/bvh.hpp pelt/skin/warm_towel.hpp)
fi
cxx=${CXX:-g++}
inc=${PELT_INCLUDE:-include}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-28s %8s %8s %10s\n' header "cpu s" "MB" "lines"
for h in "${headers[@]}"; do
  if [[ "$h" == "<standard headers>" ]]; then
    # what pelt's headers include from the standard library and GLM
    printf '#include <algorithm>\n#include <cmath>\n#include <cstring>\n#include <vector>\n#include <new>\n#include <type_traits>\n#include <glm/glm.hpp>\n' >"$tmp/tu.cpp"
  else
    [[ -f $inc/$h ]] || { echo "no $inc/$h" >&2; continue; }
    printf '#include <%s>\n' "$h" >"$tmp/tu.cpp"
  fi
  times=()
  mem=0
  for ((r = 0; r < runs; ++r)); do
    /usr/bin/time -f '%U %S %M' -o "$tmp/t" "$cxx" -std=c++17 -O2 -fno-exceptions -fno-rtti -I"$inc" -c "$tmp/tu.cpp" -o "$tmp/tu.o"
    read -r u s m <"$tmp/t"
    times+=("$(echo "$u + $s" | bc)")
    mem=$m
  done
  median=$(printf '%s\n' "${times[@]}" | sort -n | sed -n "$(((runs + 1) / 2))p")
  lines=$("$cxx" -std=c++17 -I"$inc" -E "$tmp/tu.cpp" | wc -l)
  printf '%-28s %8.2f %8d %10d\n' "$h" "$median" $((mem / 1024)) "$lines"
done
