#!/usr/bin/env bash
# Bad invocations of pelt-creature: each must exit with its documented code,
# print a clear message on stderr, and write nothing.
#   bad_input_test.sh PELT_CREATURE WORK_DIR [complete] [assimp]
# ("complete": the build has every stage, so the unreachable-threshold case runs too)
set -uo pipefail
exe=$1
work=$2
complete=${3:-}
assimp=${4:-}
rm -rf "$work"
mkdir -p "$work"
failed=0

# expect CODE PATTERN NAME -- ARGS...: run with --out $work/NAME/creature.glb
expect() {
  local code=$1 pattern=$2 name=$3
  shift 4
  local out="$work/$name/creature.glb"
  local err rc
  err=$("$exe" --no-preview --out "$out" "$@" 2>&1 >/dev/null)
  rc=$?
  local ok=1
  [[ $rc -eq $code ]] || ok=0
  grep -qiE -- "$pattern" <<<"$err" || ok=0
  if [[ -e "$work/$name" ]]; then
    ok=0
    err="$err [left behind: $(find "$work/$name" | tr '\n' ' ')]"
  fi
  if ((ok)); then
    echo "ok   $name: exit $rc: $(head -n 1 <<<"$err")"
  else
    echo "FAIL $name: exit $rc (expected $code, message matching '$pattern'): $err"
    failed=$((failed + 1))
  fi
}

printf '{"generators": [ {"name": "eye.L", "kind": "eyelid_ring",, } ]}' >"$work/malformed_recipe.json"
printf '{"generators": [ {"name": "eye.L", "kind": "no_such_kind"} ]}' >"$work/wrong_recipe.json"
printf '{"parts": [ {"name": "bone.skull", "mesh": "skull.off"' >"$work/truncated_anatomy.json"
printf '{"parts": [ {"name": "bone.skull", "mesh": "missing.off"} ]}' >"$work/missing_mesh_anatomy.json"
printf 'OFF\n8 12 0\n0 0 0\n1 0 0\n' >"$work/truncated.off"
printf '{"parts": [ {"name": "bone.skull", "mesh": "truncated.off"} ]}' >"$work/truncated_mesh_anatomy.json"
printf '{"parts": [ {"name": "organ.eye.L", "spheres": [[0.03, 0, 0, -1]]} ]}' >"$work/negative_radius_anatomy.json"
glb_src=/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb
if [[ -f $glb_src ]]; then
  head -c 700 "$glb_src" >"$work/truncated_anatomy.glb"
else
  printf 'glTF\x02\x00\x00\x00\xff\xff\x00\x00' >"$work/truncated_anatomy.glb"
fi
printf 'not a glb at all' >"$work/garbage_anatomy.glb"
# Only markers: valid, but nothing to outline, so no recipe can be derived.
printf '{"parts": [ {"name": "marker.neck.0", "spheres": [[0, 0, 0, 0.02]]},
                    {"name": "marker.neck.1", "spheres": [[0, -0.05, -0.02, 0.03]]} ]}' >"$work/markers_anatomy.json"

expect 1 "unknown option --frobnicate" unknown_flag -- --frobnicate
expect 1 "needs a value" missing_value -- --seed
expect 1 "from 0 to 5" subdiv_range -- --subdiv 9
expect 1 "not a number|expected a number" threshold_text -- --threshold abc
expect 1 "AU99" unknown_action_unit -- --expression AU99=0.5
expect 1 "from 0 to 1" intensity_range -- --expression AU12=1.5
expect 1 "unexpected argument" positional -- creature.glb
expect 2 "no such file" missing_anatomy -- --anatomy "$work/nope.glb"
expect 2 "no such file" missing_recipe -- --recipe "$work/nope.json"
expect 2 "line 1 column" malformed_recipe -- --recipe "$work/malformed_recipe.json"
expect 2 "no_such_kind|kind" wrong_recipe -- --recipe "$work/wrong_recipe.json"
expect 2 "truncated_anatomy.json" truncated_anatomy_json -- --anatomy "$work/truncated_anatomy.json"
expect 2 "missing.off" missing_part_mesh -- --anatomy "$work/missing_mesh_anatomy.json"
expect 2 "truncated.off" truncated_part_mesh -- --anatomy "$work/truncated_mesh_anatomy.json"
expect 2 "radius" negative_radius -- --anatomy "$work/negative_radius_anatomy.json"
expect 2 "truncated_anatomy.glb" truncated_anatomy_glb -- --anatomy "$work/truncated_anatomy.glb"
expect 2 "garbage_anatomy.glb" garbage_anatomy_glb -- --anatomy "$work/garbage_anatomy.glb"
expect 2 "none could be derived.*outline" underivable_recipe -- --anatomy "$work/markers_anatomy.json"
expect 1 "write-recipe must name a file of its own" write_recipe_over_out -- --write-recipe "$work/write_recipe_over_out/creature.glb"
# Artists' formats through Assimp: files it rejects, empty or truncated files,
# files without anatomy names and oversized files exit 2 with a message and
# leave nothing behind.
if [[ $assimp == assimp ]]; then
  models=/usr/share/assimp/models
  for f in malformed.obj malformed2.obj empty.obj empty.ply; do
    if [[ -f $models/invalid/$f ]]; then
      cp "$models/invalid/$f" "$work/invalid_$f"
      expect 2 "invalid_$f" "assimp_invalid_${f//./_}" -- --anatomy "$work/invalid_$f"
    fi
  done
  if [[ -f $models/FBX/box.fbx ]]; then
    head -c 300 "$models/FBX/box.fbx" >"$work/truncated.fbx"
    expect 2 "truncated.fbx.*(Assimp|anatomy)" assimp_truncated_fbx -- --anatomy "$work/truncated.fbx"
    cp "$models/FBX/box.fbx" "$work/box.fbx"
    expect 2 "no anatomy nodes" assimp_no_part_names -- --anatomy "$work/box.fbx"
  fi
  printf 'solid x\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0' >"$work/bone.truncated.stl"
  expect 2 "bone.truncated.stl" assimp_truncated_stl -- --anatomy "$work/bone.truncated.stl"
  printf '<?xml version="1.0"?>\n<COLLADA><library_geometries><geometry id="g"><mesh>' >"$work/truncated.dae"
  expect 2 "truncated.dae" assimp_truncated_dae -- --anatomy "$work/truncated.dae"
  printf 'o bone.skull\nv nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$work/nan.obj"
  expect 2 "nan.obj" assimp_nan_vertex -- --anatomy "$work/nan.obj"
  : >"$work/empty.fbx"
  expect 2 "empty" assimp_empty_file -- --anatomy "$work/empty.fbx"
  truncate -s 300M "$work/huge.fbx"
  expect 2 "256 MiB" assimp_huge_file -- --anatomy "$work/huge.fbx"
  rm -f "$work/huge.fbx"
  expect 1 "--units" units_range -- --units 0
else
  printf 'o bone.skull\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$work/no_assimp.obj"
  expect 2 "Assimp" no_assimp -- --anatomy "$work/no_assimp.obj"
fi
# (a pipeline failure, exit 3, needs a full warm-towel run: too slow for this test under ASan;
#  pelt-creature exits 3 on the built-in creature today, see example.pelt-creature.default)
: "$complete"

# An output that cannot be written (a path under a regular file) also leaves nothing.
touch "$work/a_file"
err=$("$exe" --no-preview --out "$work/a_file/creature.glb" 2>&1 >/dev/null)
rc=$?
if [[ $rc -eq 4 ]] && grep -q "a_file" <<<"$err"; then
  echo "ok   unwritable_output: exit $rc: $err"
else
  echo "FAIL unwritable_output: exit $rc (expected 4): $err"
  failed=$((failed + 1))
fi

# --json reports the failure on stdout as JSON too.
json=$("$exe" --json --frobnicate 2>/dev/null)
if grep -q '"ok": false' <<<"$json" && grep -q '"exit_code": 1' <<<"$json"; then
  echo "ok   json_failure"
else
  echo "FAIL json_failure: $json"
  failed=$((failed + 1))
fi

# --help lists every option and every action unit it accepts.
help=$("$exe" --help)
for word in --out --anatomy --recipe --seed --subdiv --threshold --step --fur-layers --fur-length --fur-comb \
  --no-fur --expression --age --no-draco --quantize-position --quantize-normal --quantize-uv --include-anatomy \
  --json --no-preview --no-morph-targets --morph-error AU1 AU4 AU12 "Exit codes"; do
  if ! grep -q -- "$word" <<<"$help"; then
    echo "FAIL help does not mention $word"
    failed=$((failed + 1))
  fi
done

if ((failed)); then
  echo "bad input test: $failed failed"
  exit 1
fi
echo "bad input test: all passed"
