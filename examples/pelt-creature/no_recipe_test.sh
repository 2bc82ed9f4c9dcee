#!/usr/bin/env bash
# pelt-creature without --recipe: the recipe is derived from the part names.
#   no_recipe_test.sh PELT_CREATURE DIR [WRITE_ARTIST_ANATOMY]
# The built-in creature's anatomy, written to glTF, grows a creature with no
# recipe that keeps the fit's guarantees (--strict: no penetration, no
# self-intersection, every anatomy point inside); the recipe written with
# --write-recipe, read back, grows the same skin; an edited recipe does not.
set -euo pipefail
exe=$1
mkdir -p "$2"
cd "$2"
rm -rf out && mkdir -p out
run() { "$exe" --no-preview --no-fur --quiet --json "$@"; }
field() {  # field REPORT SECTION KEY
  node -e 'const r = require(process.argv[1]).summary; const v = (r[process.argv[2]] || {})[process.argv[3]];
           if (v === undefined) { console.error("no " + process.argv[2] + "." + process.argv[3]); process.exit(1); }
           console.log(v);' "$(pwd)/$1" "$2" "$3"
}

run --include-anatomy --out out/builtin.glb >out/builtin.report.json
run --anatomy out/builtin.glb --strict --out out/derived.glb --write-recipe out/derived.recipe.json >out/derived.report.json
test -s out/derived.glb && test -s out/derived.recipe.json
for key in penetrations self_intersections uncontained_points; do
  v=$(field out/derived.report.json warm_towel "$key")
  [[ $v == 0 ]] || { echo "FAIL derived recipe: $key = $v" >&2; exit 1; }
done
echo "ok   the built-in anatomy from glTF grew with a derived recipe under --strict:" \
     "0 penetrations, 0 self-intersections, 0 anatomy points outside"
grep -q '"mouth.upper"' out/derived.recipe.json || { echo "FAIL the derived recipe has no mouth" >&2; exit 1; }
grep -q '"eyelid_ring"' out/derived.recipe.json || { echo "FAIL the derived recipe has no eyelid ring" >&2; exit 1; }

run --anatomy out/builtin.glb --strict --recipe out/derived.recipe.json --out out/again.glb >out/again.report.json
h1=$(field out/derived.report.json skin hash)
h2=$(field out/again.report.json skin hash)
[[ $h1 == "$h2" ]] || { echo "FAIL --write-recipe read back grows skin $h2, not $h1" >&2; exit 1; }
echo "ok   --write-recipe read back grows the same skin (hash $h1)"

# The comparison can fail: one generator changed, another skin.
node -e 'const fs = require("fs"); const r = JSON.parse(fs.readFileSync(process.argv[1]));
         const g = r.generators.find(g => g.kind === "eyelid_ring"); g.count = (g.count || 8) + 2;
         fs.writeFileSync(process.argv[2], JSON.stringify(r));' out/derived.recipe.json out/edited.recipe.json
run --anatomy out/builtin.glb --recipe out/edited.recipe.json --out out/edited.glb >out/edited.report.json
h3=$(field out/edited.report.json skin hash)
[[ $h3 != "$h1" ]] || { echo "FAIL an edited recipe grew the same skin $h1" >&2; exit 1; }
echo "ok   an edited recipe grows another skin ($h3)"

# Artists' files (written by Assimp's exporter in the test setup, one mesh per
# part named by the convention, no pelt extras: muscles and lips are meshes):
# Collada in centimeters with Z up, ASCII FBX in centimeters with Y up (Assimp
# 5.2.5 cannot read its own binary FBX back). Each grows a creature with no
# recipe under --strict, with lips on a mouth opening; units and axes were
# read: both give the same outline and rings, in meters.
if [[ -n ${3:-} ]]; then
  for f in dae fbx; do
    "$3" "out/head.$f" >/dev/null
    run --anatomy "out/head.$f" --strict --out "out/$f.glb" --write-recipe "out/$f.recipe.json" >"out/$f.report.json"
    test -s "out/$f.glb" && test -s "out/$f.recipe.json"
    for key in penetrations self_intersections uncontained_points; do
      v=$(field "out/$f.report.json" warm_towel "$key")
      [[ $v == 0 ]] || { echo "FAIL head.$f: $key = $v" >&2; exit 1; }
    done
    grep -q '"mouth.upper"' "out/$f.recipe.json" || { echo "FAIL head.$f: the derived recipe has no mouth" >&2; exit 1; }
    s=$(field "out/$f.report.json" lips spheres)
    [[ $s -gt 0 ]] || { echo "FAIL head.$f: no lips grown" >&2; exit 1; }
    echo "ok   head.$f grew a creature with a derived recipe under --strict: 0 penetrations, 0 self-intersections," \
         "0 anatomy points outside, lips of $s spheres ($(wc -c <"out/$f.glb") bytes)"
  done
  node -e '
const a = require(process.argv[1]), b = require(process.argv[2]);
if (a.outline.join(",") !== b.outline.join(",")) { console.error("FAIL DAE and FBX outlines differ"); process.exit(1); }
for (const n of ["eye.L", "eye.L.outer", "mouth.upper", "mouth.lower", "neck.0", "neck.lower"])
  if (!a.generators.find(g => g.name === n) || !b.generators.find(g => g.name === n)) { console.error("FAIL no " + n); process.exit(1); }
const eye = a.generators.find(g => g.name === "eye.L"), eyeb = b.generators.find(g => g.name === "eye.L");
// The built-in eyeball has a radius near 13 mm: its eyelid ring sits 0.12 radii out.
if (!(eye.distance > 0.001 && eye.distance < 0.002)) { console.error("FAIL eyelid distance", eye.distance); process.exit(1); }
if (Math.abs(eye.distance - eyeb.distance) > 1e-5) { console.error("FAIL eyelid distances differ", eye.distance, eyeb.distance); process.exit(1); }
if (Math.abs(eye.direction[1] - eyeb.direction[1]) > 1e-3) { console.error("FAIL gaze differs (axes)", eye.direction, eyeb.direction); process.exit(1); }
' "$(pwd)/out/dae.recipe.json" "$(pwd)/out/fbx.recipe.json"
  echo "ok   DAE (Z up) and FBX (Y up) in centimeters give the same outline and rings in meters"
  # --units overrides the file's unit: 2 cm per unit, the head is twice as large.
  run --anatomy out/head.fbx --units 0.02 --no-morph-targets --out out/big.glb --write-recipe out/big.recipe.json >/dev/null
  node -e '
const a = require(process.argv[1]), b = require(process.argv[2]);
const d = r => r.generators.find(g => g.name === "eye.L").distance;
const k = d(b) / d(a);
if (!(k > 1.99 && k < 2.01)) { console.error("FAIL --units 0.02: ratio", k); process.exit(1); }
' "$(pwd)/out/fbx.recipe.json" "$(pwd)/out/big.recipe.json"
  echo "ok   --units 0.02 overrides the file's centimeters"
fi
