#!/usr/bin/python3
"""The layering of shaderconf's tree, checked (docs/development.md, "Layout").

Every project include ("dir/file.h") of a file must name a file in its own layer or in one
the layer is allowed to use: the stages of a test go bottom to top (reference maths, the
harness's core, compile, judge, registry, vulkan, run, report, then the scenes, the suite, the
golden images, the tools, and over all of them the benchmarks and the tests), and nothing
includes upward or sideways. The allowances form an order: no two layers may use each other
(the check refuses to run on a table that lets them), so a dependency has one direction. The
layers that must not need Vulkan do not include its headers either.

With --no-vulkan ARCHIVE...: each archive (judge, registry, report) may reference no symbol of
the Vulkan loader (vk*) nor any symbol that the Vulkan layer's archive (--vulkan-archive)
defines, which proves they build and link without Vulkan.
"""
import argparse
import os
import re
import subprocess
import sys

REFERENCE = ["reference/numerics", "reference/texture", "reference/common", "reference/rt"]
HARNESS = ["harness/core", "harness/compile", "harness/judge", "harness/derive", "harness/registry",
           "harness/vulkan", "harness/run", "harness/report", "harness/mutate"]

# Layer -> the layers its files may include (besides its own).
ALLOWED = {
    "reference/numerics": [],
    "reference/texture": ["reference/numerics"],
    "reference/common": ["reference/numerics", "reference/texture"],
    # The path tracer's maths builds on the shading maths (pt_sampling's BRDF), never back.
    "reference/rt": ["reference/numerics", "reference/texture", "reference/common"],
    "harness/core": [],
    "harness/compile": ["harness/core"],
    "harness/judge": ["harness/core"] + REFERENCE,
    "harness/derive": ["harness/core", "harness/compile"] + REFERENCE,
    "harness/registry": ["harness/core", "harness/compile", "harness/judge"] + REFERENCE,
    "harness/vulkan": ["harness/core", "harness/compile"],
    "harness/run": ["harness/core", "harness/compile", "harness/judge", "harness/derive", "harness/registry",
                    "harness/vulkan"] + REFERENCE,
    "harness/report": ["harness/core", "harness/compile", "harness/judge", "harness/registry"] + REFERENCE,
    # The mutation campaign runs the suite and writes its results: it stands over run and report.
    "harness/mutate": ["harness/core", "harness/compile", "harness/judge", "harness/derive", "harness/registry",
                       "harness/vulkan", "harness/run", "harness/report"] + REFERENCE,
    # The scenes are the suite's toolkit: the suite's files declare functions that run them.
    "suite/scenes": HARNESS + REFERENCE + ["generated"],
    "suite": HARNESS + REFERENCE + ["suite/scenes", "generated"],
    "imaging": HARNESS + REFERENCE + ["suite", "suite/scenes"],
    "tools": HARNESS + REFERENCE + ["suite", "suite/scenes", "imaging", "generated"],
    "tools/generators": REFERENCE,
    # The benchmarks and the tests stand over everything they measure or test; the tests'
    # folders share their helpers (tests/gpu_test.h), and nothing below includes them.
    "bench": HARNESS + REFERENCE + ["suite", "suite/scenes", "imaging", "generated"],
    "tests": HARNESS + REFERENCE + ["suite", "suite/scenes", "imaging", "tools", "generated"],
    "tests/harness": HARNESS + REFERENCE + ["suite", "suite/scenes", "imaging", "tools", "generated", "tests"],
    "tests/fuzz": HARNESS + REFERENCE,
}
TOPS = ["reference", "harness", "suite", "imaging", "tools", "bench", "tests"]
NO_VULKAN = REFERENCE + ["harness/core", "harness/compile", "harness/judge", "harness/derive",
                         "harness/registry", "harness/report"]
SOURCES = (".h", ".cpp")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def table_problems(allowed):
    """Pairs of layers that may include each other: a table with one is not an order."""
    pairs = sorted({tuple(sorted((a, b))) for a, uses in allowed.items() for b in uses
                    if b != a and a in allowed.get(b, [])})
    return [f"the table lets {a} and {b} include each other: a dependency has one direction" for a, b in pairs]


def layer_of(rel, allowed):
    d = os.path.dirname(rel)
    return d if d in allowed else None


def include_problems(root, allowed=None):
    allowed = ALLOWED if allowed is None else allowed
    problems, checked = table_problems(allowed), 0
    for top in TOPS:
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if not name.endswith(SOURCES):
                    continue
                rel = os.path.relpath(os.path.join(dirpath, name), root)
                layer = layer_of(rel, allowed)
                if layer is None:
                    problems.append(f"{rel}: in no layer (a new folder needs its place in tests/layering/check_layers.py)")
                    continue
                with open(os.path.join(root, rel), encoding="utf-8") as f:
                    for n, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        kind, path = m.groups()
                        if kind == "<":
                            if path.startswith("vulkan/") and layer in NO_VULKAN:
                                problems.append(f"{rel}:{n}: includes <{path}>, but {layer} must not need Vulkan")
                            continue
                        if not path.endswith((".h", ".hpp")):
                            continue  # GLSL text inside a raw string, not a C++ include
                        checked += 1
                        target = os.path.dirname(path)
                        if target == layer:
                            pass
                        elif target not in allowed.get(layer, []):
                            problems.append(f"{rel}:{n}: includes {path}: {layer} may not include {target or '(the root)'} "
                                            f"(allowed: {', '.join(allowed[layer]) or 'its own folder only'})")
                            continue
                        if target != "generated" and not os.path.isfile(os.path.join(root, path)):
                            problems.append(f"{rel}:{n}: includes {path}, which does not exist")
    return problems, checked


def symbols(nm, archive, undefined):
    out = subprocess.run([nm, "-u" if undefined else "--defined-only", "-C", archive],
                         check=True, capture_output=True, text=True).stdout
    names = set()
    for line in out.splitlines():
        line = line.strip()
        if not line or line.endswith(":"):
            continue
        parts = line.split(None, 2 if not undefined else 1)
        name = parts[-1]
        if not undefined and len(parts) == 3 and parts[1] in "TtDdBbRrVvWw":
            names.add(name)
        elif undefined:
            names.add(name)
    return names


def vulkan_problems(nm, archives, vulkan_archive):
    problems = []
    vulkan_defined = symbols(nm, vulkan_archive, False) if vulkan_archive else set()
    for a in archives:
        for s in sorted(symbols(nm, a, True)):
            if re.match(r"^vk[A-Z]", s):
                problems.append(f"{os.path.basename(a)} references the Vulkan loader's {s}")
            elif s in vulkan_defined:
                problems.append(f"{os.path.basename(a)} references {s}, defined by the Vulkan layer")
    return problems


def self_test():
    """The check must fail on the slips it exists for: an upward include (the maths into the
    judge, the scenes into the suite that runs them, the shading maths into the path tracer's,
    the harness into the tests), a sideways one (report -> vulkan), a benchmark into the tools,
    Vulkan's header in the judge, a folder in no layer, and a table whose layers may include
    each other."""
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        def write(rel, text):
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
        write("harness/vulkan/context.h", "")
        write("harness/registry/registry.h", "")
        write("suite/domains.h", "")
        write("reference/rt/pt_sampling.h", "")
        write("tests/gpu_test.h", "")
        write("tools/commands.h", "")
        write("reference/numerics/interval.h", '#include "harness/judge/judge.h"\n')
        write("harness/judge/judge.h", "#include <vulkan/vulkan.h>\n")
        write("harness/report/results.h", '#include "harness/vulkan/context.h"\n#include "harness/registry/registry.h"\n')
        write("harness/misc/x.h", "")
        write("suite/scenes/scene.h", '#include "suite/domains.h"\n')
        write("reference/common/brdf.h", '#include "reference/rt/pt_sampling.h"\n')
        write("harness/run/runner.h", '#include "tests/gpu_test.h"\n')
        write("bench/bench.cpp", '#include "tools/commands.h"\n')
        # Allowed, and must stay quiet: the tests over the tools and the suite over the scenes.
        write("tests/test_cli.cpp", '#include "tools/commands.h"\n#include "suite/scenes/scene.h"\n')
        write("suite/shadow.cpp", '#include "suite/scenes/scene.h"\n')
        problems, _ = include_problems(root)
        expected = ["reference/numerics/interval.h:1: includes harness/judge/judge.h",
                    "harness/judge/judge.h:1: includes <vulkan/vulkan.h>",
                    "harness/report/results.h:1: includes harness/vulkan/context.h",
                    "harness/misc/x.h: in no layer",
                    "suite/scenes/scene.h:1: includes suite/domains.h",
                    "reference/common/brdf.h:1: includes reference/rt/pt_sampling.h",
                    "harness/run/runner.h:1: includes tests/gpu_test.h",
                    "bench/bench.cpp:1: includes tools/commands.h"]
        # A table that lets the suite and its scenes include each other is refused as a whole.
        both_ways = dict(ALLOWED, **{"suite/scenes": ALLOWED["suite/scenes"] + ["suite"]})
        problems += table_problems(both_ways)
        expected.append("the table lets suite and suite/scenes include each other")
        missed = [e for e in expected if not any(p.startswith(e) for p in problems)]
        extra = [p for p in problems if not any(p.startswith(e) for e in expected)]
        for m in missed:
            print("self-test: not caught:", m)
        for x in extra:
            print("self-test: wrongly reported:", x)
        if missed or extra:
            return 1
    print(f"layering self-test: the {len(expected)} planted slips caught, nothing else")
    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--self-test", action="store_true")
    ap.add_argument("--root")
    ap.add_argument("--nm")
    ap.add_argument("--vulkan-archive")
    ap.add_argument("--no-vulkan", nargs="*", default=None)
    args = ap.parse_args()
    if args.self_test:
        return self_test()
    if args.no_vulkan is not None:
        problems = vulkan_problems(args.nm, args.no_vulkan, args.vulkan_archive)
        what = f"{len(args.no_vulkan)} archives ({len(symbols(args.nm, args.vulkan_archive, False))} symbols of the Vulkan layer)"
    else:
        problems, checked = include_problems(args.root)
        what = f"{checked} project includes"
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} layering problems")
        return 1
    print(f"layering: {what} checked, none crosses a layer")
    return 0


if __name__ == "__main__":
    sys.exit(main())
