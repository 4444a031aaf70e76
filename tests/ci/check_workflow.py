#!/usr/bin/python3
"""The example CI workflow (examples/ci/) parses, and every shaderconf and bootstrap command in
it exists: each `shaderconf SUB [SUB2]` is a subcommand of the built tool and each of its
`--options` is one that subcommand takes (read from its --help), and each `tools/bootstrap CMD`
is one of the bootstrap's commands. A renamed option breaks the copied pipeline; this breaks
first."""
import argparse
import re
import shlex
import subprocess
import sys

import yaml


def help_of(tool, words):
    out = subprocess.run([tool] + words + ["--help"], capture_output=True, text=True)
    return out.returncode, out.stdout + out.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tool", required=True)
    ap.add_argument("--bootstrap", required=True)
    ap.add_argument("--expect-problem", action="append", default=[],
                    help="a planted mistake: exit 0 only when a problem names each of these")
    ap.add_argument("workflow")
    args = ap.parse_args()
    with open(args.workflow, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    problems, checked = [], 0
    if not isinstance(doc, dict) or "jobs" not in doc:
        print(f"{args.workflow}: not a workflow (no jobs)")
        return 1
    with open(args.bootstrap, encoding="utf-8") as f:
        bootstrap_cmds = set(re.findall(r"^  ([a-z]+)\)", f.read(), re.M))
    for job in doc["jobs"].values():
        for step in job.get("steps", []):
            script = step.get("run")
            if not script:
                continue
            # Shell continuation lines joined, `${{ ... }}` expressions as a placeholder word.
            text = re.sub(r"\$\{\{[^}]*\}\}", "X", script.replace("\\\n", " "))
            for line in text.splitlines():
                for command in re.split(r"&&|\|\||;", line):
                    try:
                        words = shlex.split(command)
                    except ValueError as e:
                        problems.append(f"cannot split {command!r}: {e}")
                        continue
                    for i, w in enumerate(words):
                        if w.endswith("tools/bootstrap"):
                            checked += 1
                            if i + 1 >= len(words) or words[i + 1] not in bootstrap_cmds:
                                problems.append(f"`{command.strip()}`: bootstrap has no command {words[i + 1:i + 2]} "
                                                f"(it has {sorted(bootstrap_cmds)})")
                        if w.endswith("tools/shaderconf"):
                            checked += 1
                            sub = [x for x in words[i + 1:i + 3] if not x.startswith("-")][:1]
                            rc, text_help = help_of(args.tool, sub)
                            if not sub or rc != 0:
                                problems.append(f"`{command.strip()}`: shaderconf has no subcommand {sub}")
                                continue
                            # A second word that is a subcommand of it (baseline update, history list).
                            if i + 2 < len(words) and not words[i + 2].startswith("-"):
                                rc2, text2 = help_of(args.tool, sub + [words[i + 2]])
                                if rc2 == 0:
                                    text_help = text2
                            for opt in words[i + 1:]:
                                if opt.startswith("--"):
                                    name = opt.split("=")[0]
                                    if not re.search(r"(^|[\s,])" + re.escape(name) + r"\b", text_help):
                                        problems.append(f"`shaderconf {' '.join(sub)}` takes no option {name}")
    for p in problems:
        print(p)
    if args.expect_problem:
        missed = [e for e in args.expect_problem if not any(e in p for p in problems)]
        for m in missed:
            print(f"the planted mistake {m!r} was not caught")
        return 1 if missed else 0
    if checked == 0:
        problems.append("no shaderconf or bootstrap command found")
        print(problems[-1])
    if problems:
        return 1
    print(f"{args.workflow}: {checked} commands checked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
