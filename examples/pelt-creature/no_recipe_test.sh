#!/usr/bin/env bash
# pelt-creature without --recipe: the recipe is derived from the part names.
#   no_recipe_test.sh PELT_CREATURE DIR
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
