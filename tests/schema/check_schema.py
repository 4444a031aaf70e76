#!/usr/bin/python3
"""The published JSON Schemas (schema/) against real output, with Debian's python3-jsonschema.

    check_schema.py --schema-dir DIR [--tool SHADERCONF] [--baseline B.json]... RESULTS.json...

Every results file and baseline given must validate; with --tool, so must a fresh small run
and the baseline `baseline update` makes from it. Then the schema must reject the wrong
documents of issue 12 (mutations of the first results file): a schema that accepts anything
would pass the first half. Exit 1 with the reasons on any mismatch.
"""
import argparse
import copy
import json
import os
import subprocess
import sys
import tempfile

import jsonschema


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def validators(schema_dir):
    results = load(os.path.join(schema_dir, "results.schema.json"))
    baseline = load(os.path.join(schema_dir, "baseline.schema.json"))
    for s in (results, baseline):
        jsonschema.Draft202012Validator.check_schema(s)
    # The baseline schema refers to the results schema's definitions by its $id.
    store = {results["$id"]: results, baseline["$id"]: baseline}
    resolver = jsonschema.RefResolver.from_schema(baseline, store=store)
    return (jsonschema.Draft202012Validator(results),
            jsonschema.Draft202012Validator(baseline, resolver=resolver))


def errors_of(validator, doc):
    return ["/".join(str(p) for p in e.absolute_path) + ": " + e.message for e in validator.iter_errors(doc)]


def mutations(doc):
    """(name, document) pairs the schema must reject."""
    def mutated(name, change):
        d = copy.deepcopy(doc)
        change(d)
        return name, d

    def fn(d):
        return d["functions"][0]

    def valued(d):
        """The first recorded value with inputs (largest_errors[0] of the first function that has one)."""
        return next(f["largest_errors"][0] for f in d["functions"] if f.get("largest_errors") and f["largest_errors"][0].get("inputs"))

    out = [("top-level array", []), ("top-level string", "shaderconf-results")]
    for key in ("max_ulp", "p999_ulp", "nonfinite"):
        for bad in ("abc", None, True, -1, 1e30):
            out.append(mutated(f"stats.{key} = {bad!r}", lambda d, k=key, b=bad: fn(d)["stats"].__setitem__(k, b)))
        out.append(mutated(f"stats.{key} missing", lambda d, k=key: fn(d)["stats"].pop(k)))
    for bad in (-1, 1e30, "7"):
        out.append(mutated(f"samples = {bad!r}", lambda d, b=bad: fn(d).__setitem__("samples", b)))
    for key in ("id", "file", "verdict", "samples", "values", "failed", "stats"):
        out.append(mutated(f"{key} missing", lambda d, k=key: fn(d).pop(k)))
    out += [
        mutated("pass with 1047066 failed", lambda d: fn(d).__setitem__("failed", 1047066)),
        mutated("pass with a failing strict judge", lambda d: fn(d)["strict"].__setitem__("verdict", "fail")),
        mutated("pass with a failing derived reference",
                lambda d: fn(d).__setitem__("derived", {"verdict": "fail", "values": 4096, "failed": 3})),
        mutated("pass with a port that disagrees with the code",
                lambda d: fn(d).__setitem__("derived", {"verdict": "pass", "port": {"verdict": "fail", "failed": 2}})),
        mutated("verdict passed", lambda d: fn(d).__setitem__("verdict", "passed")),
        mutated("driver_id ../../escaped", lambda d: d["driver"].__setitem__("driver_id", "../../escaped")),
        mutated("driver x", lambda d: d.__setitem__("driver", "x")),
        mutated("selection listed twice", lambda d: d["selection"]["functions"].append(d["selection"]["functions"][0])),
        mutated("selection of a number", lambda d: d["selection"]["functions"].append(7)),
        mutated("version 3", lambda d: d.__setitem__("version", 3)),
        # Issue 28: version 1's inputs by name (the JSON library sorted them) in a version 2
        # document, and the reverse.
        mutated("version 2 with inputs by name", lambda d: valued(d).__setitem__(
            "inputs", {i["name"]: i["bits"] for i in valued(d)["inputs"]})),
        mutated("version 1 with inputs as a list", lambda d: d.__setitem__("version", 1)),
        mutated("an input without bits", lambda d: valued(d)["inputs"][0].pop("bits")),
        mutated("an input's bits in decimal", lambda d: valued(d)["inputs"][0].__setitem__("bits", "0.5")),
        mutated("another format", lambda d: d.__setitem__("format", "shaderconf-baseline")),
        mutated("dispatch_s negative", lambda d: fn(d).__setitem__("dispatch_s", -0.5)),
        # Issue 26, item 7: an `untested` object passed `gate --untested` with a new function.
        mutated("coverage.untested an object",
                lambda d: d["coverage"].__setitem__("untested", {"function": "new_fn", "file": "x.glsl", "line": 3})),
        mutated("coverage.untested missing", lambda d: d["coverage"].pop("untested")),
        mutated("coverage.untested[0].line = 'x'", lambda d: d["coverage"]["untested"][0].__setitem__("line", "x")),
        mutated("coverage.untested[0] without a function", lambda d: d["coverage"]["untested"][0].pop("function")),
        mutated("coverage.tested = -1", lambda d: d["coverage"].__setitem__("tested", -1)),
        mutated("coverage a list", lambda d: d.__setitem__("coverage", [])),
    ]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--schema-dir", required=True)
    ap.add_argument("--tool")
    ap.add_argument("--baseline", action="append", default=[])
    ap.add_argument("results", nargs="+")
    args = ap.parse_args()
    results_v, baseline_v = validators(args.schema_dir)
    problems = []

    def check(validator, path, doc=None):
        errs = errors_of(validator, load(path) if doc is None else doc)
        print(f"{path}: {'valid' if not errs else 'INVALID'}")
        problems.extend(f"{path}: {e}" for e in errs[:10])

    for path in args.results:
        check(results_v, path)
    for path in args.baseline:
        check(baseline_v, path)

    if args.tool:
        with tempfile.TemporaryDirectory(prefix="shaderconf-schema-") as tmp:
            out = os.path.join(tmp, "fresh.json")
            run = subprocess.run([args.tool, "run", "--filter", "D_GGX,Fd_Lambert", "--max-samples", "4096",
                                  "--history", "off", "--output", out], capture_output=True, text=True)
            if not os.path.exists(out):
                problems.append(f"shaderconf run wrote no results (exit {run.returncode}):\n{run.stdout}{run.stderr}")
            else:
                check(results_v, "fresh run (D_GGX, Fd_Lambert, 4096 samples)", load(out))
                bdir = os.path.join(tmp, "baseline")
                upd = subprocess.run([args.tool, "baseline", "update", out, "--baseline", bdir, "--accept-failures"],
                                     capture_output=True, text=True)
                made = [os.path.join(bdir, f) for f in os.listdir(bdir)] if os.path.isdir(bdir) else []
                if upd.returncode != 0 or len(made) != 1:
                    problems.append(f"baseline update of the fresh run (exit {upd.returncode}):\n{upd.stdout}{upd.stderr}")
                else:
                    check(baseline_v, "baseline of the fresh run", load(made[0]))

    first = load(args.results[0])
    if "coverage" not in first:
        problems.append(f"{args.results[0]} records no coverage: the coverage mutations would test nothing")
    elif not first["coverage"].get("untested"):
        # Every function of this library is judged (by its port or its code): an untested one,
        # with the reason the run gives, is planted so that the coverage mutations below break
        # an entry that the schema accepts.
        first["coverage"]["untested"] = [{"function": "planted_fn", "file": "x.glsl", "line": 3,
                                          "why": "an out parameter (a declaration with a wrapper can judge it)"}]
        if errors_of(results_v, first):
            problems.append("the schema refuses a valid untested entry: %s" % errors_of(results_v, first))
    for name, doc in mutations(first):
        if not errors_of(results_v, doc):
            problems.append(f"the schema accepts a wrong document: {name}")
    print(f"{len(mutations(first))} wrong documents checked")

    # A baseline's untested list (what `gate --untested` compares with) of another shape.
    for path in args.baseline:
        base = load(path)
        if "untested" not in base:
            continue
        for name, bad in (("an object", {"f": "g"}), ("a number in it", [7]), ("an empty name in it", [""])):
            doc = copy.deepcopy(base)
            doc["untested"] = bad
            if not errors_of(baseline_v, doc):
                problems.append(f"the baseline schema accepts untested as {name} ({path})")

    for p in problems:
        print("FAIL", p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
