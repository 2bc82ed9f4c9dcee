#!/usr/bin/env python3
"""Check pelt's layering from the #include lines of include/pelt/.

Layers, lowest first:
  core -> geometry -> anatomy -> skin, fur, wrinkles, tissue -> creature.hpp -> io
A header may include headers of its own module and of lower layers only; the
four modules of the middle layer do not include each other (what they share
lives lower down, like pelt/anatomy/facs.hpp). pelt/pelt.hpp is the umbrella
and may include anything. Below io no header includes a third-party library
other than GLM (the header-only core needs nothing else).

  check_layers.py [INCLUDE_DIR]   exit 1 and name every offending line
  check_layers.py --self-test     prove the check catches violations
"""
import pathlib
import re
import sys
import tempfile

LAYERS = {
    "core": 0,
    "geometry": 1,
    "anatomy": 2,
    "skin": 3, "fur": 3, "wrinkles": 3, "tissue": 3,
    "creature": 4,   # pelt/creature.hpp and anything under pelt/creature/
    "io": 5,
    "umbrella": 6,   # pelt/pelt.hpp
}
TOP_LEVEL = {"pelt.hpp": "umbrella", "creature.hpp": "creature"}
THIRD_PARTY_BELOW_IO = re.compile(r"^(nlohmann/|draco/|tiny_gltf|stb|assimp/|stb/)")
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')


def module_of(rel):
    """The module of a header path relative to the include dir ('pelt/x/y.hpp')."""
    parts = rel.split("/")
    if len(parts) < 2 or parts[0] != "pelt":
        return None
    if len(parts) == 2:
        return TOP_LEVEL.get(parts[1])
    return parts[1] if parts[1] in LAYERS else None


def check(include_dir):
    include_dir = pathlib.Path(include_dir)
    errors = []
    headers = sorted(include_dir.glob("pelt/**/*.hpp"))
    if not headers:
        errors.append(f"{include_dir}: no headers under pelt/")
    for path in headers:
        rel = path.relative_to(include_dir).as_posix()
        mod = module_of(rel)
        if mod is None:
            errors.append(f"{rel}: not in any layer (add its module to LAYERS in {pathlib.Path(__file__).name})")
            continue
        for lineno, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE_RE.match(line)
            if not m:
                continue
            target = m.group(1)
            if target.startswith("pelt/"):
                tmod = module_of(target)
                if tmod is None:
                    errors.append(f"{rel}:{lineno}: includes {target}, which is in no layer")
                elif tmod != mod and LAYERS[tmod] >= LAYERS[mod]:
                    kind = "a sibling" if LAYERS[tmod] == LAYERS[mod] else "a higher"
                    errors.append(f"{rel}:{lineno}: {mod} includes {target} ({kind} layer: {tmod})")
            elif LAYERS[mod] < LAYERS["io"] and THIRD_PARTY_BELOW_IO.match(target):
                errors.append(f"{rel}:{lineno}: {mod} includes <{target}> (only io and above may use it)")
    return errors


def self_test():
    cases = {
        "pelt/fur/a.hpp": ('#include "pelt/io/gltf.hpp"\n', "higher layer"),
        "pelt/tissue/b.hpp": ('#include "pelt/wrinkles/runtime.hpp"\n', "sibling"),
        "pelt/geometry/c.hpp": ("#include <pelt/anatomy/anatomy.hpp>\n", "higher layer"),
        "pelt/anatomy/d.hpp": ("#include <nlohmann/json.hpp>\n", "only io"),
        "pelt/widgets/e.hpp": ("\n", "not in any layer"),
    }
    good = {
        "pelt/core/ok.hpp": "#include <glm/vec3.hpp>\n",
        "pelt/skin/ok.hpp": '#include "pelt/anatomy/ok.hpp"\n#include "pelt/skin/other.hpp"\n',
        "pelt/io/ok.hpp": '#include "pelt/fur/ok.hpp"\n#include <nlohmann/json.hpp>\n',
        "pelt/pelt.hpp": '#include "pelt/io/ok.hpp"\n',
    }
    with tempfile.TemporaryDirectory() as d:
        root = pathlib.Path(d)
        for rel, text in good.items():
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_text(text)
        if check(root):
            print("self-test: a clean tree was flagged:", *check(root), sep="\n  ")
            return 1
        for rel, (text, expect) in cases.items():
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_text(text)
            errs = [e for e in check(root) if e.startswith(rel)]
            (root / rel).unlink()
            if not any(expect in e for e in errs):
                print(f"self-test: {rel} with {text.strip()!r} was not flagged as '{expect}': {errs}")
                return 1
    print("check_layers self-test: every violation caught")
    return 0


def main(argv):
    if len(argv) > 1 and argv[1] == "--self-test":
        return self_test()
    include_dir = argv[1] if len(argv) > 1 else pathlib.Path(__file__).resolve().parents[2] / "include"
    errors = check(include_dir)
    for e in errors:
        print(e)
    if errors:
        print(f"check_layers: {len(errors)} include(s) break the layering "
              "core -> geometry -> anatomy -> skin/fur/wrinkles/tissue -> creature.hpp -> io")
        return 1
    print("check_layers: include graph follows the layers")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
