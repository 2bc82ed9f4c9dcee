#!/usr/bin/env bash
# Side-by-side glTF Draco encoding: pelt (gltf_roundtrip example) vs Debian's
# draco_transcoder vs glTF Transform's `gltf-transform draco`, on the same
# uncompressed inputs at the same quantization (position 14, normal 10,
# texcoord 12 bits). CPU time (user + sys) per process, best of N runs, with
# its wall time (process start and file I/O included for all three), and the
# output size. Every output is decoded
# again with tools/check_gltf.mjs (triangle count must match).
#
#   tools/bench_gltf.sh [BUILD_DIR] [RUNS]     (BUILD_DIR: a Release build with
#   -DPELT_BUILD_BENCHMARKS=ON; default build/rel)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/rel}
runs=${2:-3}
bench=$build/benchmarks/gltf/pelt_gltf_bench
pelt=$build/examples/gltf_roundtrip/gltf_roundtrip
gt=tools/node_modules/.bin/gltf-transform
for tool in "$bench" "$pelt"; do
  [[ -x $tool ]] || { echo "missing $tool: cmake --build $build --target pelt_gltf_bench gltf_roundtrip" >&2; exit 1; }
done
command -v draco_transcoder >/dev/null || { echo "draco_transcoder missing (apt-get install draco)" >&2; exit 1; }
[[ -x $gt ]] || { echo "$gt missing (cd tools && npm ci)" >&2; exit 1; }

out=$build/bench_gltf
mkdir -p "$out"
"$bench" --write-inputs "$out" > "$out/inputs.txt"

best_time() {  # best CPU time (user + sys, ms) of "$@" over $runs runs; wall time beside it
  local best=999999999 best_wall=0 line real user sys cpu
  for ((r = 0; r < runs; r++)); do
    line=$( { TIMEFORMAT='%R %U %S'; time "$@" >/dev/null 2>&1; } 2>&1 ) || { echo "FAILED: $*" >&2; return 1; }
    read -r real user sys <<<"$line"
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%d", (u + s) * 1000 }')
    if ((cpu < best)); then best=$cpu; best_wall=$(awk -v r="$real" 'BEGIN { printf "%d", r * 1000 }'); fi
  done
  echo "$best/$best_wall"
}

printf "%-20s %9s | %-22s | %-22s | %-22s | %-22s\n" mesh triangles "pelt s5 cpu/wall bytes" \
  "pelt s3 cpu/wall bytes" "transcoder cpu/wall bytes" "gltf-transform cpu/wall bytes"
while read -r input verts tris rest; do
  name=$(basename "$input" .raw.glb)
  t_p5=$(best_time "$pelt" "$input" "$out/$name.pelt5.glb" --bits 14 --speed 5)
  t_p3=$(best_time "$pelt" "$input" "$out/$name.pelt3.glb" --bits 14 --speed 3)
  t_dt=$(best_time draco_transcoder -i "$input" -o "$out/$name.transcoder.glb" -qp 14 -qn 10 -qt 12)
  t_gt=$(best_time "$gt" draco "$input" "$out/$name.gltft.glb" --quantize-position 14 --quantize-normal 10 \
         --quantize-texcoord 12 --encode-speed 5 --decode-speed 5)
  for f in pelt5 pelt3 transcoder gltft; do
    node tools/check_gltf.mjs "$out/$name.$f.glb" --expect-triangles "$tris" >/dev/null \
      || { echo "decode check failed for $out/$name.$f.glb" >&2; exit 1; }
  done
  size() { stat -c %s "$1"; }
  printf "%-20s %9s | %11s %10s | %11s %10s | %11s %10s | %11s %10s\n" "$name" "$tris" \
    "$t_p5" "$(size "$out/$name.pelt5.glb")" "$t_p3" "$(size "$out/$name.pelt3.glb")" \
    "$t_dt" "$(size "$out/$name.transcoder.glb")" "$t_gt" "$(size "$out/$name.gltft.glb")"
done < "$out/inputs.txt"
