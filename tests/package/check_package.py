#!/usr/bin/env python3
"""The installed package, as a renderer's repository uses it (docs/your-tree.md, "Your own functions
and ports"):

  1. `cmake --install` of this build tree into a prefix inside the build tree;
  2. what is there: the tool, the harness's libraries, the suite's and the cli's objects, the
     CMake package, the headers at their include paths (every quoted include of an installed
     header resolves inside the installed tree); nothing of the tests, the benchmarks,
     shaderconf-golden, the generators or the device tools;
  3. no source-tree or build-tree path in any installed file (binary or text): an installed
     tool must judge the tree it is given, never this checkout. The scan is first run on a
     planted copy of the installed tool, which it must catch, so that a scan that finds
     nothing is known to be able to find something;
  4. examples/consumer configured and built against the prefix alone (find_package(shaderconf
     CONFIG)), compiling only its own file, for x86-64-v2 (-march=x86-64-v2: no AVX); the
     package's exported options name no -march of their own, and the built tool's AVX and
     AVX-512 instructions are all in the interval lanes' level code (sc::lanes_v3, _v4), which
     runs only where the CPU has them: the rest of the tool, the package's code and the
     consumer's own, runs on a CPU without AVX;
  5. its tool on examples/consumer/shaders: its own reinhard_luma passes, the project's D_GGX
     (which that tree does not define) is missing and the run exits 0; the tree's functions
     with no port (luminance, desaturate) are judged from their code, and nothing of the
     stage file forward.frag is read; the same run on the lanes of x86-64-v2
     (SHADERCONF_LANES=v2: 2 lanes, no AVX) reaches the same results, bit for bit;
  6. the same tree with one constant of reinhard_luma changed: the run reports fail and exits
     non-zero;
  7. the gate as a renderer's CI runs it: a baseline made from the passing run, which then
     passes the gate (with --untested: the untested functions are in the baseline), and the
     wrong version's results, which it refuses.

  check_package.py --source-dir SRC --build-dir BUILD --work-dir BUILD/package-test
                   --cmake CMAKE --generator GEN --cxx-compiler CXX
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

FUNCTION = "reinhard_luma"
# The line of shaders/common/tonemap.glsl the wrong version changes, and its wrong form: the
# 1 of Reinhard's 1 / (1 + L) off by one part in a thousand.
RIGHT_LINE = "return rgb / (1.0 + luminance(rgb));"
WRONG_LINE = "return rgb / (1.001 + luminance(rgb));"

problems = []


def problem(text):
    problems.append(text)
    print("PROBLEM: " + text, flush=True)


def step(text):
    print("== " + text, flush=True)


def run(cmd, cwd=None, env=None, check=True):
    print("$ " + " ".join(str(c) for c in cmd), flush=True)
    t0 = time.monotonic()
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    print(r.stdout, end="" if r.stdout.endswith("\n") or not r.stdout else "\n")
    print("   (exit %d, %.1f s)" % (r.returncode, time.monotonic() - t0), flush=True)
    if check and r.returncode != 0:
        raise SystemExit("FAILED: %s exited %d" % (cmd[0], r.returncode))
    return r


def paths_in(root, needles):
    """Every (file, needle) where a file below root holds one of the needles, as bytes:
    compiled-in strings of binaries and objects as well as text."""
    found = []
    for f in sorted(Path(root).rglob("*")):
        if f.is_symlink() or not f.is_file():
            continue
        data = f.read_bytes()
        for n in needles:
            if n.encode() in data:
                found.append((f, n))
    return found


def check_layout(prefix):
    expected = [
        "bin/shaderconf",
        "lib/cmake/shaderconf/shaderconfConfig.cmake",
        "lib/cmake/shaderconf/shaderconfConfigVersion.cmake",
        "lib/cmake/shaderconf/shaderconfTargets.cmake",
        "include/shaderconf/harness/registry/declare.h",
        "include/shaderconf/harness/vulkan/context.h",
        "include/shaderconf/reference/common/brdf.h",
        "include/shaderconf/reference/numerics/interval.h",
        "include/shaderconf/suite/domains.h",
        "include/shaderconf/tools/commands.h",
    ]
    expected += ["lib/libshaderconf_%s.a" % s for s in
                 ("compile", "mutate", "judge", "registry", "vulkan", "run", "report")]
    for e in expected:
        if not (prefix / e).is_file():
            problem("not installed: " + e)
    for lib in ("shaderconf_suite", "shaderconf_cli"):
        if not list(prefix.glob("lib/shaderconf/objects-*/%s/*.o" % lib)):
            problem("no objects of %s installed under lib/shaderconf/" % lib)
    # This repository's own tools, tests and data stay out of the package.
    bins = sorted(p.name for p in (prefix / "bin").iterdir())
    if bins != ["shaderconf"]:
        problem("bin/ holds %s, where only the tool belongs" % bins)
    forbidden = re.compile(r"^(shaderconf-golden|libshaderconf_golden\.a|gen_(poisson|sobol|blue_noise)|"
                           r"device-(run|pack)|bootstrap|test_.*|bench.*)$")
    for f in prefix.rglob("*"):
        rel = f.relative_to(prefix)
        if forbidden.match(f.name) or any(part in ("tests", "bench", "imaging", "golden") for part in rel.parts):
            problem("installed, but this repository's own: " + str(rel))


def check_includes(include_root):
    """Every #include "x" of an installed header resolves in the installed tree, as the
    compiler resolves it: beside the including file, then from the include directory."""
    directive = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
    headers = sorted(include_root.rglob("*.h"))
    if not headers:
        problem("no headers under " + str(include_root))
    before = len(problems)
    for h in headers:
        for n, line in enumerate(h.read_text().splitlines(), 1):
            m = directive.match(line)
            if m and not ((h.parent / m.group(1)).is_file() or (include_root / m.group(1)).is_file()):
                problem('%s:%d includes "%s", which is not installed' % (h.relative_to(include_root), n, m.group(1)))
    if len(problems) == before:
        print("   %d installed headers, every quoted include found" % len(headers))


def check_no_tree_paths(prefix, work, needles):
    # The scan must catch a planted path, or its silence below means nothing: a copy of the
    # installed tool with the source dir appended, as a compiled-in string would sit in it.
    plant = work / "plant"
    plant.mkdir()
    shutil.copy2(prefix / "bin" / "shaderconf", plant / "shaderconf")
    with open(plant / "shaderconf", "ab") as f:
        f.write(b"\0" + needles[0].encode() + b"/glsl\0")
    if not paths_in(plant, needles):
        problem("the path scan misses a source-dir path planted in a copy of the tool")
    shutil.rmtree(plant)
    found = paths_in(prefix, needles)
    for f, n in found:
        problem("%s holds the path %s" % (f.relative_to(prefix), n))
    if not found:
        print("   no file of %s holds any of %s" % (prefix, needles))


# Mnemonics of VEX- and EVEX-encoded instructions (AVX, AVX2, FMA, AVX-512) begin with v;
# verr and verw are older. AVX-512 is told by its registers: zmm, the mask registers k0-k7,
# or xmm16-31 and ymm16-31.
VEX = re.compile(r"^v(?!err|erw)[a-z0-9]+")
AVX512 = re.compile(r"%(zmm\d+|k[0-7]\b|[xy]mm(1[6-9]|2\d|3[01])\b)")


def check_instruction_levels(binary, own=None):
    """Every function of `binary` holding AVX instructions is of the lanes' v3 or v4 level, and
    every one holding AVX-512 of v4; and the lanes of both levels are there, those of the port
    named `own` among them (else the check would pass on a tool without run-time lanes)."""
    # Mangled names: a function is of a level when it is declared in that level's namespace
    # (sc::lanes_v4::..., a lambda local to such a function), not merely of its types.
    prefixes = {level: tuple("_Z%sN%s2sc8%s" % (z, k, level) for z in ("", "Z") for k in ("", "K"))
                for level in ("lanes_v3", "lanes_v4")}
    r = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(binary)], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        problem("objdump -d %s exited %d" % (binary, r.returncode))
        return
    func, outside, levels = None, {}, {"lanes_v3": 0, "lanes_v4": 0}
    own_v4 = False
    for line in r.stdout.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if m:
            func = m.group(1)
            continue
        parts = line.split("\t")
        if func is None or len(parts) < 2:
            continue
        ins = parts[1].strip()
        if not VEX.match(ins):
            continue
        level = next((lv for lv, p in prefixes.items() if func.startswith(p)), None)
        if level:
            levels[level] += 1
            own_v4 |= level == "lanes_v4" and own is not None and own in func
        if level is None or (level == "lanes_v3" and AVX512.search(ins)):
            outside.setdefault(func, ins)
    for func, ins in sorted(outside.items())[:10]:
        problem("%s runs %r outside the lanes of its level: a CPU without it would die there" % (demangled(func)[:160], ins))
    if len(outside) > 10:
        problem("%d more functions likewise" % (len(outside) - 10))
    for level, n in levels.items():
        if n == 0:
            problem("no instruction of the %s lanes in %s: the run-time lanes are not compiled in" % (level, binary.name))
    if own is not None and not own_v4:
        problem("the port %s has no AVX-512 lanes in %s" % (own, binary.name))
    if not outside:
        print("   AVX and AVX-512 only in the lanes' level code (%d and %d instructions in lanes_v3 and lanes_v4)"
              % (levels["lanes_v3"], levels["lanes_v4"]))


def demangled(name):
    r = subprocess.run(["c++filt", name], stdout=subprocess.PIPE, text=True)
    return r.stdout.strip() or name


def same_results(a, b):
    """The functions of two results files, their timings aside."""
    def strip(f):
        return {k: v for k, v in f.items() if not k.endswith("_s")}
    (_, fa), (_, fb) = results_of(a), results_of(b)
    return {k: strip(v) for k, v in fa.items()} == {k: strip(v) for k, v in fb.items()}


def results_of(path):
    doc = json.loads(Path(path).read_text())
    return doc, {f["id"]: f for f in doc["functions"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--source-dir", required=True, type=Path)
    ap.add_argument("--build-dir", required=True, type=Path)
    ap.add_argument("--work-dir", required=True, type=Path)
    ap.add_argument("--cmake", default="cmake")
    ap.add_argument("--generator", default="Unix Makefiles")
    ap.add_argument("--cxx-compiler", default="c++")
    a = ap.parse_args()
    source, build, work = a.source_dir.resolve(), a.build_dir.resolve(), a.work_dir.resolve()
    t_start = time.monotonic()

    # A fresh prefix each time: a file a previous install left would pass the checks unseen.
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    prefix = work / "prefix"

    step("install the build tree")
    run([a.cmake, "--install", build, "--prefix", prefix])

    step("what is installed")
    check_layout(prefix)
    check_includes(prefix / "include" / "shaderconf")

    step("no source-tree or build-tree path in an installed file")
    # Both as given and as resolved (a symlinked checkout writes either); the build dir is
    # usually below the source dir, but need not be.
    needles = []
    for p in (a.source_dir, source, a.build_dir, build):
        s = str(p.absolute()).rstrip("/")
        if s not in needles:
            needles.append(s)
    check_no_tree_paths(prefix, work, needles)

    step("the example consumer, against the installed package only")
    consumer_build = work / "consumer-build"
    run([a.cmake, "-S", source / "examples" / "consumer", "-B", consumer_build, "-G", a.generator,
         "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_CXX_COMPILER=" + a.cxx_compiler,
         # A CI runner's CPU: no AVX, whatever this machine has.
         "-DCMAKE_CXX_FLAGS=-march=x86-64-v2",
         "-DCMAKE_PREFIX_PATH=" + str(prefix),
         # Only the prefix: not a build tree some user package registry remembers.
         "-DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON", "-DCMAKE_FIND_PACKAGE_NO_SYSTEM_PACKAGE_REGISTRY=ON"])
    cache = (consumer_build / "CMakeCache.txt").read_text()
    m = re.search(r"^shaderconf_DIR:PATH=(.*)$", cache, re.M)
    if not m or Path(m.group(1)).resolve() != (prefix / "lib" / "cmake" / "shaderconf").resolve():
        problem("the consumer found shaderconf at %s, not in the prefix" % (m.group(1) if m else "nowhere"))
    run([a.cmake, "--build", consumer_build, "--parallel", "2"])
    # The package's code arrives compiled: the consumer compiles its own file, and only it.
    objects = sorted(p.name for p in consumer_build.rglob("*.o"))
    if objects != ["tonemap.cpp.o"]:
        problem("the consumer's build compiled %s, where only tonemap.cpp.o belongs" % objects)
    tool = consumer_build / "consumer-shaderconf"
    # The package's own options: nothing of the machine that built it.
    targets = (prefix / "lib" / "cmake" / "shaderconf" / "shaderconfTargets.cmake").read_text()
    if "-march" in targets or "-mavx" in targets:
        problem("the installed targets pass on an instruction set: %s" %
                sorted(set(re.findall(r"-m(?:arch=\S+|avx\S*)", targets))))
    step("the consumer's tool runs on a CPU without AVX, but for the lanes' level code")
    check_instruction_levels(tool, own="reinhard")
    check_instruction_levels(prefix / "bin" / "shaderconf")

    # The runs' environment: the SPIR-V cache inside the work dir (fresh, and not the user's
    # ~/.cache), no history, nothing the caller's environment would add to the library. The
    # device is the harness's default (lavapipe), with the validation layer where installed,
    # as for the project's own tool tests.
    env = dict(os.environ)
    for v in ("SHADERCONF_LIBRARY_ROOT", "SHADERCONF_INCLUDE_PATH", "SHADERCONF_DEVICE"):
        env.pop(v, None)
    env["SHADERCONF_CACHE_DIR"] = str(work / "spirv-cache")
    env["SHADERCONF_HISTORY"] = "off"

    step("the installed tool runs from the prefix")
    run([prefix / "bin" / "shaderconf", "--version"], cwd=work, env=env)

    step("the consumer's tool on its tree: its function passes")
    shaders = source / "examples" / "consumer" / "shaders"
    passing = work / "pass.json"
    r = run([tool, "run", "--library-root", shaders, "--filter", FUNCTION + ",D_GGX,luminance,desaturate",
             "--history", "off", "--output", passing], cwd=work, env=env, check=False)
    if r.returncode != 0:
        problem("the run of the example tree exited %d, not 0" % r.returncode)
    if passing.is_file():
        doc, fns = results_of(passing)
        if fns.get(FUNCTION, {}).get("verdict") != "pass":
            problem("%s: verdict %s, not pass" % (FUNCTION, fns.get(FUNCTION, {}).get("verdict")))
        # The project's own suite is linked in too: its functions the tree lacks are missing.
        if fns.get("D_GGX", {}).get("verdict") != "missing":
            problem("D_GGX: verdict %s, not missing" % fns.get("D_GGX", {}).get("verdict"))
        # The tree's functions with no port are judged from their own code, where they live.
        for name, file in (("luminance", "common/luma.glsl"), ("desaturate", "post/grade.glsl")):
            got = fns.get(name, {})
            if (got.get("verdict"), got.get("judged_by"), got.get("file")) != ("pass", "code", file):
                problem("%s: %s, judged by %r in %r, not a pass judged by its code in %s" %
                        (name, got.get("verdict"), got.get("judged_by"), got.get("file"), file))
        untested = {(u["function"], u["file"]) for u in doc.get("coverage", {}).get("untested", [])}
        if untested:
            problem("coverage lists untested functions although every one is judged: %s" % sorted(untested))
        if any(f.get("file", "").endswith(".frag") or name == "shade" for name, f in fns.items()):
            problem("the run read the stage file forward.frag: %s" % sorted(fns))
        # The lanes of x86-64-v2, the ones a CPU without AVX runs: the same results.
        on_v2 = work / "pass-v2.json"
        r = run([tool, "run", "--library-root", shaders, "--filter", FUNCTION + ",D_GGX,luminance,desaturate",
                 "--history", "off", "--output", on_v2], cwd=work, env=dict(env, SHADERCONF_LANES="v2"), check=False)
        if r.returncode != 0 or not on_v2.is_file():
            problem("the run on the lanes of x86-64-v2 exited %d" % r.returncode)
        elif not same_results(passing, on_v2):
            problem("the run on the lanes of x86-64-v2 reached other results than the run on this CPU's")
        else:
            print("   the same results on the lanes of x86-64-v2 (SHADERCONF_LANES=v2) as on this CPU's")
    else:
        problem("no results file from the passing run")

    step("a wrong version of the function fails")
    wrong = work / "wrong-shaders"
    shutil.copytree(shaders, wrong)
    tonemap = wrong / "common" / "tonemap.glsl"
    text = tonemap.read_text()
    if text.count(RIGHT_LINE) != 1:
        raise SystemExit("FAILED: %s no longer holds the line %r to change" % (tonemap, RIGHT_LINE))
    tonemap.write_text(text.replace(RIGHT_LINE, WRONG_LINE))
    failing = work / "fail.json"
    r = run([tool, "run", "--library-root", wrong, "--filter", FUNCTION, "--history", "off", "--output", failing],
            cwd=work, env=env, check=False)
    if r.returncode == 0:
        problem("the run of the wrong version exited 0")
    if failing.is_file():
        _, fns = results_of(failing)
        if fns.get(FUNCTION, {}).get("verdict") != "fail":
            problem("wrong %s: verdict %s, not fail" % (FUNCTION, fns.get(FUNCTION, {}).get("verdict")))
    else:
        problem("no results file from the failing run")

    step("the gate a renderer's CI runs: baseline from the passing run, the wrong run refused")
    baseline = work / "baseline"
    run([tool, "baseline", "update", passing, "--baseline", baseline], cwd=work, env=env, check=False)
    if run([tool, "gate", passing, "--baseline", baseline, "--untested"], cwd=work, env=env,
           check=False).returncode != 0:
        problem("the gate refused the run its baseline was made from")
    if run([tool, "gate", failing, "--baseline", baseline], cwd=work, env=env, check=False).returncode == 0:
        problem("the gate passed the wrong version")

    print("%.1f s" % (time.monotonic() - t_start))
    if problems:
        print("%d problem(s):\n  %s" % (len(problems), "\n  ".join(problems)))
        return 1
    print("the installed package and its example consumer are as they should be")
    return 0


if __name__ == "__main__":
    sys.exit(main())
