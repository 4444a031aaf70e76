#!/usr/bin/python3
"""The example CI workflows (examples/ci/) parse, and every shaderconf and bootstrap command in
them exists: each `shaderconf SUB [SUB2]` is a subcommand of the built tool and each of its
`--options` is one that subcommand takes (read from its --help), and each `tools/bootstrap CMD`
is one of the bootstrap's commands. A renamed option breaks the copied pipeline; this breaks
first. GitHub Actions workflows (jobs: with steps: and run:) and GitLab CI files (jobs with
script:, before_script:, after_script:) are both read. That the workflows work is
run_workflow.py's to show, by running them."""
import argparse
import re
import shlex
import subprocess
import sys

import yaml


def help_of(tool, words):
    out = subprocess.run([tool] + words + ["--help"], capture_output=True, text=True)
    return out.returncode, out.stdout + out.stderr


def scripts_of(doc):
    """The shell scripts of a GitHub workflow's steps or of a GitLab CI file's jobs; None for neither."""
    if not isinstance(doc, dict):
        return None
    if isinstance(doc.get("jobs"), dict):
        return [step["run"] for job in doc["jobs"].values() for step in job.get("steps", []) if step.get("run")]
    jobs = [job for name, job in doc.items() if isinstance(job, dict) and not name.startswith(".") and "script" in job]
    if not jobs:
        return None
    out = []
    for job in jobs:
        for key in ("before_script", "script", "after_script"):
            lines = job.get(key) or []
            out.extend([lines] if isinstance(lines, str) else lines)
    return out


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
    scripts = scripts_of(doc)
    if scripts is None:
        print(f"{args.workflow}: neither a GitHub workflow (jobs:) nor a GitLab CI file (jobs with script:)")
        return 1
    with open(args.bootstrap, encoding="utf-8") as f:
        bootstrap_cmds = set(re.findall(r"^  ([a-z]+)\)", f.read(), re.M))
    for script in scripts:
        # Shell continuation lines joined, `${{ ... }}` expressions as a placeholder word.
        text = re.sub(r"\$\{\{[^}]*\}\}", "X", script.replace("\\\n", " "))
        for line in text.splitlines():
            # Only the lines that name a tool: others may hold quoted programs (python3 -c '...;
            # ...') that a split at `;` would cut inside their quotes.
            if "tools/shaderconf" not in line and "tools/bootstrap" not in line:
                continue
            for command in re.split(r"&&|\|\||;", line):
                try:
                    words = shlex.split(command, comments=True)
                except ValueError as e:
                    problems.append(f"cannot split {command!r}: {e}")
                    continue
                for i, w in enumerate(words):
                    if w.endswith("tools/bootstrap"):
                        checked += 1
                        if i + 1 >= len(words) or words[i + 1] not in bootstrap_cmds:
                            problems.append(f"`{command.strip()}`: bootstrap has no command {words[i + 1:i + 2]} "
                                            f"(it has {sorted(bootstrap_cmds)})")
                    # The tool as a command, not as the operand of an option (`[ -x .../shaderconf ]`).
                    if w.endswith("tools/shaderconf") and not (i > 0 and words[i - 1].startswith("-")):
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
                        # An option inside a shell expansion (`${url:+--dashboard-url "$url"}`) too.
                        for word in words[i + 1:]:
                            for name in re.findall(r"(?:^|(?<=[+:=\s]))--[A-Za-z][\w-]*", word):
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
