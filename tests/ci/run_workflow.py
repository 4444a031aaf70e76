#!/usr/bin/python3
"""The example CI workflows (examples/ci/), run: their steps executed in order, with the
environment the CI sets, in a scratch renderer repository, for the cases a pull-request gate
meets (issue 28). For each case the exit code, the JUnit, the comment and the results must
agree, and say what the case expects.

The scratch repository (made here, under --work-dir): a bare "origin" and, per job, a fresh
clone as the workspace. Its tree is laid out unlike this project's glsl/: shaders/pbr/brdf.glsl
(this checkout's common/brdf.glsl, including "constants.glsl" relative to itself),
shaders/post/noise.glsl, a stage file shaders/forward.frag, and the baseline made by the tool
and committed in ci/shaderconf/ on main.

What is emulated, and why:
  - GitHub: the `run:` steps run as GitHub runs them (bash -e, the job's and step's env, the
    GITHUB_* variables, an event payload file at GITHUB_EVENT_PATH, GITHUB_STEP_SUMMARY and
    GITHUB_OUTPUT files, a fake HOME for `git config --global`). `${{ }}` expressions and `if:`
    are evaluated here (dotted contexts, ||, &&, ==, !=, !, always(), success(), failure());
    an expression it cannot read fails the test rather than being skipped. The `uses:` steps
    are done here: actions/checkout of the renderer = a clone of the scratch origin at the
    evaluated ref (all branches fetched, as fetch-depth 0 does), of the tool = this build (see
    below); actions/cache, cache/restore, cache/save = a directory kept between jobs (exact key,
    else the newest of a restore-keys prefix); upload/download-artifact = a directory per
    run; the comment and test-report actions = their inputs checked to exist and parse. Any
    other action fails the test.
  - GitLab: the `shaderconf` job's before_script and script run in one bash -e shell, with
    the CI_* variables of a merge-request (or default-branch) pipeline, the job's rules'
    variables and the global variables expanded; its caches restored and saved; the checkout
    is the merge request's head, detached, with no remote-tracking branch (as GitLab's
    fetch leaves it), so the script's own fetch of the target branch is needed. Then the
    `pages` job's script on the artifacts, whose path_prefix must be where the comment links.
  - The tool: the steps that fetch and build it (apt-get, `tools/bootstrap build`, the tool's
    checkout) are replaced by this build's binary at .shaderconf/build/tools/shaderconf,
    since building shaderconf takes minutes; every other line runs as written.

  run_workflow.py --tool BUILD/tools/shaderconf --source-dir SRC --work-dir DIR
                  [--github FILE --github-publish FILE] [--gitlab FILE]
                  [--expect-broken CASE ...]   (a planted broken workflow: those cases must fail)
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

problems = []
current_case = [""]


def problem(text):
    problems.append((current_case[0], text))
    print(f"PROBLEM [{current_case[0]}]: {text}", flush=True)


def sh(cmd, cwd=None, env=None, check=True):
    r = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout}")
    return r


def git(repo, *args, env=None):
    return sh(["git", "-C", str(repo)] + list(args), env=env).stdout.strip()


GIT_ENV = dict(os.environ, GIT_AUTHOR_NAME="dev", GIT_AUTHOR_EMAIL="dev@example.com",
               GIT_COMMITTER_NAME="dev", GIT_COMMITTER_EMAIL="dev@example.com")

# ----------------------------------------------------------------------------------------------
# GitHub expressions: the subset the examples use, parsed properly; anything else is an error.

TOKEN = re.compile(r"\s*(?:(\|\||&&|==|!=|!|\(|\)|,)|'((?:[^']|'')*)'|([A-Za-z_][\w.\-]*)|(\d+))")


class ExprError(Exception):
    pass


def tokens_of(text):
    out, i = [], 0
    while i < len(text):
        if text[i:].strip() == "":
            break
        m = TOKEN.match(text, i)
        if not m:
            raise ExprError(f"cannot read the expression {text!r} at {text[i:]!r}")
        op, string, name, number = m.groups()
        out.append(("op", op) if op else ("str", string.replace("''", "'")) if string is not None
                   else ("name", name) if name else ("num", int(number)))
        i = m.end()
    return out


def lookup(ctx, path):
    node = ctx
    for part in path.split("."):
        if isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return None
    return node


def truthy(v):
    return v not in (None, "", False, 0)


def as_text(v):
    if v is None:
        return ""
    if v is True:
        return "true"
    if v is False:
        return "false"
    return str(v)


def evaluate(text, ctx):
    toks = tokens_of(text)
    pos = [0]

    def peek():
        return toks[pos[0]] if pos[0] < len(toks) else (None, None)

    def take():
        t = peek()
        pos[0] += 1
        return t

    def primary():
        kind, v = take()
        if kind == "op" and v == "!":
            return not truthy(primary())
        if kind == "op" and v == "(":
            r = disjunction()
            if take() != ("op", ")"):
                raise ExprError(f"unbalanced parenthesis in {text!r}")
            return r
        if kind in ("str", "num"):
            return v
        if kind == "name":
            if peek() == ("op", "("):
                take()
                if take() != ("op", ")"):
                    raise ExprError(f"function arguments are not read here: {text!r}")
                if v in ("always", "success", "failure", "cancelled"):
                    return ctx["__status__"][v]
                raise ExprError(f"unknown function {v}() in {text!r}")
            if v in ("true", "false"):
                return v == "true"
            if v.split(".")[0] not in ("github", "env", "steps", "runner", "job", "secrets", "inputs", "vars"):
                raise ExprError(f"unknown context {v!r} in {text!r}")
            return lookup(ctx, v)
        raise ExprError(f"unexpected {v!r} in {text!r}")

    def chain(ops, operand, combine):
        left = operand()
        while peek()[0] == "op" and peek()[1] in ops:
            _, op = take()
            left = combine(op, left, operand())
        return left

    def comparison():
        return chain(("==", "!="), primary,
                     lambda op, l, r: (as_text(l).lower() == as_text(r).lower()) == (op == "=="))

    def conjunction():
        return chain(("&&",), comparison, lambda op, l, r: r if truthy(l) else l)

    def disjunction():
        return chain(("||",), conjunction, lambda op, l, r: l if truthy(l) else r)

    r = disjunction()
    if pos[0] != len(toks):
        raise ExprError(f"trailing tokens in {text!r}")
    return r


def interpolate(value, ctx):
    if not isinstance(value, str):
        return value
    return re.sub(r"\$\{\{(.*?)\}\}", lambda m: as_text(evaluate(m.group(1), ctx)), value)


# ----------------------------------------------------------------------------------------------
# The scratch renderer repository.

class Scratch:
    def __init__(self, work, tool, source):
        self.work, self.tool, self.source = work, tool, source
        self.origin = work / "origin.git"
        self.dev = work / "dev"
        self.cache = work / "cache"       # actions/cache and GitLab's cache, kept between jobs
        self.artifacts = work / "artifacts"
        self.run_id = 1000

    def make(self):
        sh(["git", "init", "--quiet", "--bare", "-b", "main", str(self.origin)])
        sh(["git", "clone", "--quiet", str(self.origin), str(self.dev)])
        git(self.dev, "checkout", "--quiet", "-b", "main")
        glsl = self.source / "glsl" / "common"
        shaders = self.dev / "shaders"
        (shaders / "pbr").mkdir(parents=True)
        (shaders / "post").mkdir(parents=True)
        brdf = (glsl / "brdf.glsl").read_text()
        (shaders / "pbr" / "brdf.glsl").write_text(replaced(brdf, '#include "common/constants.glsl"', '#include "constants.glsl"'))
        shutil.copy(glsl / "constants.glsl", shaders / "pbr" / "constants.glsl")
        shutil.copy(glsl / "noise.glsl", shaders / "post" / "noise.glsl")
        (shaders / "forward.frag").write_text(
            '#version 450\n#include "pbr/brdf.glsl"\nlayout(location = 0) out vec4 colour;\n'
            "void main() { colour = vec4(D_GGX(0.5, 0.5)); }\n")
        self.commit("The renderer's shaders")
        # The baseline, made by the tool on the tree and committed, as docs/ci.md says.
        r = sh([str(self.tool), "baseline", "update", "--library-root", "shaders", "--baseline", "ci/shaderconf",
                "--history", "off"] + OVERRIDES.get("SHADERCONF_ARGS", "").split(), cwd=self.dev, check=False)
        if r.returncode != 0:
            raise RuntimeError("baseline update failed:\n" + r.stdout)
        self.commit("shaderconf baseline")
        git(self.dev, "push", "--quiet", "origin", "main", env=GIT_ENV)
        # The branch GitHub Pages serves from (github-actions-publish.yml pushes to it).
        git(self.dev, "checkout", "--quiet", "--orphan", "gh-pages")
        git(self.dev, "rm", "-r", "--quiet", "--cached", ".")
        git(self.dev, "commit", "--quiet", "--allow-empty", "-m", "pages", env=GIT_ENV)
        git(self.dev, "push", "--quiet", "origin", "gh-pages", env=GIT_ENV)
        git(self.dev, "checkout", "--quiet", "-f", "main")
        git(self.dev, "clean", "-fdq")

    def commit(self, message):
        git(self.dev, "add", "-A")
        git(self.dev, "commit", "--quiet", "-m", message, env=GIT_ENV)
        return git(self.dev, "rev-parse", "HEAD")

    def branch(self, name, start="main"):
        git(self.dev, "checkout", "--quiet", "-B", name, start)

    def edit(self, rel, old, new):
        p = self.dev / rel
        p.write_text(replaced(p.read_text(), old, new))

    def push(self, name):
        git(self.dev, "push", "--quiet", "--force", "origin", f"{name}:{name}", env=GIT_ENV)
        return git(self.dev, "rev-parse", name)

    def workspace(self, kind):
        self.run_id += 1
        ws = self.work / "jobs" / f"{self.run_id}-{kind}"
        if ws.exists():
            shutil.rmtree(ws)
        ws.mkdir(parents=True)
        home = ws.parent / f"{self.run_id}-home"
        home.mkdir(exist_ok=True)
        return ws, home

    def install_tool(self, checkout):
        # The tool's checkout and build, replaced by this build (building takes minutes).
        tools = checkout / "build" / "tools"
        tools.mkdir(parents=True, exist_ok=True)
        link = tools / "shaderconf"
        if not link.exists():
            link.symlink_to(self.tool)

    # The cache: <cache>/<scope>/<key>/<path>. GitHub scopes a cache to the ref that saved it: a
    # pull request's run reads its own ref's caches, then its base branch's, and saves to its
    # own, so pull requests never see each other's ("Restrictions for accessing a cache",
    # docs.github.com). Of a restore-keys prefix the newest entry is taken.
    def cache_restore(self, ws, path, key, prefixes=(), scopes=("gitlab",)):
        for scope in scopes:
            d = self.cache / scope
            hit = d / key
            if hit.exists():
                chosen = hit
            else:
                order = sorted(d.glob("*"), key=lambda p: p.stat().st_mtime_ns, reverse=True) if d.exists() else []
                chosen = next((p for p in order if any(p.name.startswith(x) for x in prefixes)), None)
            if chosen is None:
                continue
            src = chosen / path
            if src.exists():
                dest = ws / path
                shutil.rmtree(dest, ignore_errors=True)
                shutil.copytree(src, dest, symlinks=True)
            return chosen == hit
        return False

    def cache_save(self, ws, path, key, scope="gitlab"):
        dest = self.cache / scope / key
        if dest.exists():
            return  # a cache key is written once
        if (ws / path).exists():
            shutil.copytree(ws / path, dest / path, symlinks=True)
        else:
            dest.mkdir(parents=True)
        os.utime(dest)


def replaced(text, old, new):
    if old not in text:
        raise RuntimeError(f"fixture: {old!r} not found")
    return text.replace(old, new, 1)


# ----------------------------------------------------------------------------------------------
# GitHub Actions.

SKIPPED_RUN = ("apt-get", "tools/bootstrap build")  # the container's packages and the tool's build


def run_github(scratch, workflow_path, event_name, head_branch, base_branch, number, publish_path=None):
    wf = yaml.safe_load(Path(workflow_path).read_text())
    ws, home = scratch.workspace("github")
    head_sha = git(scratch.origin, "rev-parse", head_branch)
    repo = "renderer-org/renderer"
    event = {"repository": {"name": "renderer", "full_name": repo}}
    if event_name == "pull_request":
        event["pull_request"] = {"number": number, "head": {"sha": head_sha, "ref": head_branch, "repo": {"full_name": repo}},
                                 "base": {"ref": base_branch, "repo": {"full_name": repo}}}
    event_path = home / "event.json"
    event_path.write_text(json.dumps(event))
    github = {
        "event_name": event_name, "event": event, "repository": repo, "repository_owner": "renderer-org",
        "run_id": str(scratch.run_id), "run_attempt": "1", "server_url": "https://github.com",
        # Under pull_request GITHUB_SHA is the merge commit; the workflow checks out the head.
        "sha": "0" * 40 if event_name == "pull_request" else head_sha,
        "ref": f"refs/pull/{number}/merge" if event_name == "pull_request" else f"refs/heads/{head_branch}",
        "ref_name": f"{number}/merge" if event_name == "pull_request" else head_branch,
        "head_ref": head_branch if event_name == "pull_request" else "",
        "base_ref": base_branch if event_name == "pull_request" else "", "workspace": str(ws), "token": "fake",
    }
    summary = home / "step_summary.md"
    summary.write_text("")
    base_env = dict(os.environ, HOME=str(home), CI="true", GITHUB_ACTIONS="true", GITHUB_WORKSPACE=str(ws),
                    GITHUB_EVENT_NAME=event_name, GITHUB_EVENT_PATH=str(event_path), GITHUB_SHA=github["sha"],
                    GITHUB_REF=github["ref"], GITHUB_REF_NAME=github["ref_name"], GITHUB_HEAD_REF=github["head_ref"],
                    GITHUB_BASE_REF=github["base_ref"], GITHUB_REPOSITORY=repo, GITHUB_REPOSITORY_OWNER="renderer-org",
                    GITHUB_SERVER_URL="https://github.com", GITHUB_RUN_ID=github["run_id"], GITHUB_RUN_ATTEMPT="1",
                    GITHUB_STEP_SUMMARY=str(summary), RUNNER_TEMP=str(home), RUNNER_OS="Linux")
    for k in ("SHADERCONF_HISTORY", "SHADERCONF_LIBRARY_ROOT", "GITLAB_CI"):
        base_env.pop(k, None)
    job_name, job = next(iter(wf["jobs"].items()))
    result = run_github_job(scratch, wf, job, ws, home, github, base_env, artifacts_run=scratch.run_id)
    result["summary"] = summary.read_text()
    result["workspace"] = ws
    result["artifact"] = scratch.artifacts / str(scratch.run_id) / "shaderconf"
    if publish_path:
        result["published"] = run_github_publish(scratch, publish_path, scratch.run_id, result, repo)
    return result


def cache_scopes(github):
    """The refs whose caches a run reads, its own first (the one it saves to)."""
    own = github.get("ref", "refs/heads/main").replace("/", "_")
    base = "refs_heads_" + (github.get("base_ref") or "main")
    return [own] if own == base else [own, base]


def run_github_job(scratch, wf, job, ws, home, github, base_env, artifacts_run):
    ctx = {"github": github, "env": {}, "steps": {}, "runner": {"os": "Linux", "temp": str(home)}, "secrets": {},
           "__status__": {"always": True, "success": True, "failure": False, "cancelled": False}}
    env = {}
    for k, v in (wf.get("env") or {}).items():
        ctx["env"] = dict(env)
        env[k] = as_text(interpolate(v, ctx))
    for k, v in (job.get("env") or {}).items():
        ctx["env"] = dict(env)
        env[k] = as_text(interpolate(v, ctx))
    env.update(OVERRIDES)
    ctx["env"] = dict(env)
    failed, gate_rc, post = False, None, []
    for i, step in enumerate(job.get("steps", [])):
        ctx["__status__"].update(success=not failed, failure=failed)
        cond = step.get("if")
        run_it = truthy(evaluate(cond.replace("${{", "").replace("}}", ""), ctx)) if cond else not failed
        sid = step.get("id", f"step{i}")
        ctx["steps"][sid] = {"outputs": {}, "outcome": "skipped"}
        if not run_it:
            continue
        step_env = dict(env)
        for k, v in (step.get("env") or {}).items():
            step_env[k] = as_text(interpolate(v, ctx))
        if "run" in step:
            script = step["run"]
            if any(s in script for s in SKIPPED_RUN):
                print(f"  (replaced: {step.get('name', script.splitlines()[0])})")
                ctx["steps"][sid]["outcome"] = "success"
                continue
            script = interpolate(script, ctx)
            out_file = home / f"output-{i}"
            out_file.write_text("")
            full_env = dict(base_env, **step_env, GITHUB_OUTPUT=str(out_file))
            script_file = home / f"step-{i}.sh"
            script_file.write_text(script)
            t0 = time.monotonic()
            r = subprocess.run(["bash", "--noprofile", "--norc", "-eo", "pipefail", str(script_file)], cwd=ws,
                               env=full_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            print(f"  run {step.get('name', '')!r}: exit {r.returncode} ({time.monotonic() - t0:.1f} s)")
            if "tools/shaderconf ci" in script:
                gate_rc = r.returncode
                ctx["gate_output"] = r.stdout
            if r.returncode != 0:
                failed = True
                if "tools/shaderconf ci" not in script:
                    print(r.stdout)
            for line in out_file.read_text().splitlines():
                if "=" in line:
                    k, v = line.split("=", 1)
                    ctx["steps"][sid]["outputs"][k] = v
            ctx["steps"][sid]["outcome"] = "failure" if r.returncode else "success"
            continue
        uses = step["uses"].split("@")[0]
        w = {k: as_text(interpolate(v, ctx)) for k, v in (step.get("with") or {}).items()}
        if uses == "actions/checkout":
            if w.get("repository"):
                scratch.install_tool(ws / w["path"])
            elif w.get("ref") == "gh-pages":
                sh(["git", "clone", "--quiet", "--branch", "gh-pages", str(scratch.origin), str(ws / w["path"])])
            else:
                if w.get("fetch-depth") != "0":
                    problem("the renderer's checkout fetches no history (fetch-depth: 0), which the merge-base needs")
                sh(["git", "clone", "--quiet", "--no-checkout", str(scratch.origin), str(ws / "checkout")])
                for p in (ws / "checkout").iterdir():
                    p.rename(ws / p.name)
                (ws / "checkout").rmdir()
                git(ws, "checkout", "--quiet", "--detach", w.get("ref") or github["sha"])
        elif uses in ("actions/cache", "actions/cache/restore"):
            prefixes = [p for p in w.get("restore-keys", "").splitlines() if p]
            hit = scratch.cache_restore(ws, w["path"], w["key"], prefixes, cache_scopes(github))
            ctx["steps"][sid]["outputs"]["cache-hit"] = "true" if hit else "false"
            if uses == "actions/cache" and not hit:
                post.append((w["path"], w["key"]))
        elif uses == "actions/cache/save":
            scratch.cache_save(ws, w["path"], w["key"], cache_scopes(github)[0])
        elif uses == "actions/upload-artifact":
            dest = scratch.artifacts / str(artifacts_run) / w["name"]
            shutil.rmtree(dest, ignore_errors=True)
            if (ws / w["path"]).exists():
                shutil.copytree(ws / w["path"], dest)
            else:
                problem(f"nothing to upload at {w['path']}")
        elif uses == "actions/download-artifact":
            src = scratch.artifacts / w["run-id"] / w["name"]
            shutil.copytree(src, ws / w["path"])
        elif uses == "marocchino/sticky-pull-request-comment":
            ctx.setdefault("posted", []).append((w["number"], (ws / w["path"]).read_text()))
        elif uses == "dorny/test-reporter":
            xml = scratch.artifacts / str(github["event"]["workflow_run"]["id"]) / w["artifact"] / w["path"]
            ET.parse(xml)  # the reporter reads it: it must be JUnit XML
            ctx.setdefault("reported", []).append(xml)
        else:
            raise RuntimeError(f"the test does not emulate the action {uses}")
        ctx["steps"][sid]["outcome"] = "success"
    for path, key in post:
        scratch.cache_save(ws, path, key, cache_scopes(github)[0])
    return {"gate_rc": gate_rc, "failed": failed, "output": ctx.get("gate_output", ""), "posted": ctx.get("posted", []),
            "reported": ctx.get("reported", [])}


def run_github_publish(scratch, publish_path, gate_run, gate, repo):
    wf = yaml.safe_load(Path(publish_path).read_text())
    ws, home = scratch.workspace("github-publish")
    conclusion = "failure" if gate["failed"] else "success"
    event = {"workflow_run": {"id": gate_run, "conclusion": conclusion, "head_repository": {"full_name": repo}}}
    github = {"event_name": "workflow_run", "event": event, "repository": repo, "repository_owner": "renderer-org",
              "run_id": str(scratch.run_id), "token": "fake", "workspace": str(ws)}
    base_env = dict(os.environ, HOME=str(home), CI="true", GITHUB_ACTIONS="true", GITHUB_WORKSPACE=str(ws),
                    GITHUB_EVENT_NAME="workflow_run", GITHUB_REPOSITORY=repo, GITHUB_REPOSITORY_OWNER="renderer-org",
                    GITHUB_SERVER_URL="https://github.com", GITHUB_RUN_ID=str(scratch.run_id))
    job = next(iter(wf["jobs"].values()))
    ctx = {"github": github, "env": {}, "steps": {}, "__status__": {"always": True, "success": True, "failure": False}}
    if job.get("if") and not truthy(evaluate(job["if"], ctx)):
        return None
    r = run_github_job(scratch, wf, job, ws, home, github, base_env, artifacts_run=scratch.run_id)
    if r["failed"]:
        problem("the publishing workflow failed")
    return r


# ----------------------------------------------------------------------------------------------
# GitLab CI.

def gitlab_rule_matches(expr, variables):
    for clause in expr.split("&&"):
        clause = clause.strip()
        m = re.fullmatch(r'\$(\w+)\s*(==|!=)\s*(?:"([^"]*)"|\$(\w+))', clause)
        if m:
            left = variables.get(m.group(1), "")
            right = m.group(3) if m.group(3) is not None else variables.get(m.group(4), "")
            if (left == right) != (m.group(2) == "=="):
                return False
            continue
        m = re.fullmatch(r"\$(\w+)", clause)
        if m:
            if not variables.get(m.group(1)):
                return False
            continue
        raise RuntimeError(f"the test cannot read the GitLab rule {expr!r}")
    return True


def expand(value, variables):
    return re.sub(r"\$\{?(\w+)\}?", lambda m: variables.get(m.group(1), ""), str(value))


def gitlab_job_variables(doc, job, predefined):
    if "rules" in job and "when" in job:
        # GitLab's lint: "config key may not be used with `rules`: when".
        problem("a GitLab job has both rules and a job-level when, which GitLab refuses")
    variables = dict(predefined)
    for k, v in (doc.get("variables") or {}).items():
        variables[k] = expand(v, variables)
    for k, v in (job.get("variables") or {}).items():
        variables[k] = expand(v, variables)
    for rule in job.get("rules") or []:
        if gitlab_rule_matches(rule["if"], variables) and rule.get("when", "on_success") != "never":
            for k, v in (rule.get("variables") or {}).items():
                variables[k] = expand(v, variables)
            return variables
    return None  # no rule matched: the job is not in the pipeline


def gitlab_script(lines):
    kept = []
    for line in lines:
        if any(s in line for s in SKIPPED_RUN):
            print(f"  (replaced: {line.strip().splitlines()[0]} ...)")
            continue
        kept.append(line)
    return "\n".join(kept) + "\n"


def run_gitlab(scratch, path, head_branch, target, iid):
    doc = yaml.safe_load(Path(path).read_text())
    job = doc["shaderconf"]
    ws, home = scratch.workspace("gitlab")
    sha = git(scratch.origin, "rev-parse", head_branch)
    mr = target is not None
    predefined = {
        "CI": "true", "GITLAB_CI": "true", "CI_PIPELINE_SOURCE": "merge_request_event" if mr else "push",
        "CI_COMMIT_SHA": sha, "CI_COMMIT_REF_NAME": head_branch, "CI_DEFAULT_BRANCH": "main",
        "CI_PROJECT_URL": "https://gitlab.example.com/renderer/renderer", "CI_PROJECT_ID": "7",
        "CI_PAGES_URL": "https://renderer.pages.example.com/renderer", "CI_JOB_URL": "https://gitlab.example.com/job/1",
        "CI_PROJECT_DIR": str(ws), "CI_SERVER_URL": "https://gitlab.example.com",
    }
    if mr:
        predefined.update(CI_MERGE_REQUEST_IID=str(iid), CI_MERGE_REQUEST_TARGET_BRANCH_NAME=target,
                          CI_MERGE_REQUEST_SOURCE_BRANCH_NAME=head_branch, CI_MERGE_REQUEST_PROJECT_ID="7",
                          CI_MERGE_REQUEST_SOURCE_PROJECT_ID="7")
    else:
        predefined["CI_COMMIT_BRANCH"] = head_branch
    variables = gitlab_job_variables(doc, job, predefined)
    if variables is not None:
        variables.update(OVERRIDES)
    if variables is None:
        raise RuntimeError("the shaderconf job has no rule for this pipeline")
    # GitLab's checkout: the commit, detached, and no remote-tracking branch of the target.
    git(ws, "init", "--quiet")
    git(ws, "remote", "add", "origin", str(scratch.origin))
    git(ws, "fetch", "--quiet", "origin", head_branch)
    git(ws, "checkout", "--quiet", "--detach", sha)
    for ref in git(ws, "for-each-ref", "--format=%(refname)", "refs/remotes").splitlines():
        git(ws, "update-ref", "-d", ref)
    caches = job.get("cache") or []
    for c in caches:
        for p in c["paths"]:
            scratch.cache_restore(ws, p.rstrip("/"), "gitlab-" + expand(c["key"], variables))
    scratch.install_tool(ws / ".shaderconf")
    script = gitlab_script(list(job.get("before_script", [])) + list(job["script"]))
    (home / "job.sh").write_text(script)
    env = dict(os.environ, HOME=str(home), **variables)
    for k in ("SHADERCONF_HISTORY", "SHADERCONF_LIBRARY_ROOT", "GITHUB_ACTIONS", "GITHUB_STEP_SUMMARY"):
        env.pop(k, None)
    t0 = time.monotonic()
    r = subprocess.run(["bash", "--noprofile", "--norc", "-eo", "pipefail", str(home / "job.sh")], cwd=ws, env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(f"  gitlab job shaderconf: exit {r.returncode} ({time.monotonic() - t0:.1f} s)")
    for c in caches:
        if r.returncode == 0 or c.get("when") == "always":
            for p in c["paths"]:
                key = "gitlab-" + expand(c["key"], variables)
                shutil.rmtree(scratch.cache / "gitlab" / key, ignore_errors=True)  # GitLab overwrites a cache
                scratch.cache_save(ws, p.rstrip("/"), key)
    art = job["artifacts"]
    if art.get("when") != "always":
        problem("the artifacts are not kept when the gate fails (artifacts:when: always)")
    junit = ws / art["reports"]["junit"]
    if not junit.exists():
        problem(f"no JUnit report at {art['reports']['junit']}")
    # The pages job on the artifacts, where its path_prefix puts them.
    pages = doc["pages"]
    pvars = gitlab_job_variables(doc, pages, predefined)
    published = None
    if pvars is not None:
        pws = ws.parent / f"{ws.name}-pages"
        pws.mkdir()
        for p in art["paths"]:
            shutil.copytree(ws / p, pws / p)
        pr = subprocess.run(["bash", "-eo", "pipefail", "-c", "\n".join(pages["script"])], cwd=pws,
                            env=dict(os.environ, **pvars), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if pr.returncode != 0:
            problem("the pages job failed:\n" + pr.stdout)
        prefix = expand(pages["pages"]["path_prefix"], pvars)
        published = {"prefix": prefix, "index": pws / "public" / "index.html",
                     "url": pvars["CI_PAGES_URL"].rstrip("/") + "/" + (prefix + "/" if prefix else "")}
    return {"gate_rc": r.returncode, "failed": r.returncode != 0, "output": r.stdout, "workspace": ws,
            "artifact": ws / "shaderconf-out", "summary": None, "pages": published}


# ----------------------------------------------------------------------------------------------
# The cases, and what each output must say.

def testcases(xml_text):
    root = ET.fromstring(xml_text)
    suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
    cases = {}
    for s in suites:
        for c in s.findall("testcase"):
            cases[c.get("name")] = ("failure" if c.find("failure") is not None else "error" if c.find("error") is not None
                                    else "skipped" if c.find("skipped") is not None else "pass")
    fails = sum(int(s.get("failures", 0)) + int(s.get("errors", 0)) for s in suites)
    return cases, fails


def dashboard_points(html, function):
    m = re.search(r'<svg class="trend" data-function="%s"[^>]*data-points="(\d+)"' % re.escape(function), html)
    if m:
        return int(m.group(1))
    block = re.search(r'<svg class="trend" data-function="%s".*?</svg>' % re.escape(function), html, re.S)
    return len(re.findall(r'<circle class="pt', block.group(0))) // 2 if block else 0


def check_outputs(result, expect, provider):
    out = result["artifact"]
    rc = result["gate_rc"]
    if rc is None:
        problem("no step ran `shaderconf ci`")
        return
    if rc != expect["rc"]:
        problem(f"`shaderconf ci` exited {rc}, expected {expect['rc']}:\n{result['output'][-3000:]}")
    if result["failed"] != (expect["rc"] != 0):
        problem(f"the job {'failed' if result['failed'] else 'passed'}, but the gate's verdict is exit {expect['rc']}")
    # A job that could not judge writes no results, and says so in the rest.
    for name in ("comment.md", "junit.xml", "ci.json", "dashboard/index.html") + (("results.json",) if rc != 2 else ()):
        if not (out / name).exists():
            problem(f"no {name} among the job's outputs")
            return
    comment = (out / "comment.md").read_text()
    first = comment.splitlines()[0] if comment else ""
    cases, fails = testcases((out / "junit.xml").read_text())
    results = json.loads((out / "results.json").read_text()) if rc != 2 else {"functions": []}
    job = json.loads((out / "ci.json").read_text())
    verdict_words = {0: "passed", 1: "failed"}.get(rc, "could not judge")
    # The four agree: the exit code, the comment's first line, the JUnit counts, ci.json.
    if verdict_words not in first:
        problem(f"exit {rc} but the comment begins {first!r}")
    if (fails > 0) != (rc != 0):
        problem(f"exit {rc} but the JUnit has {fails} failures and errors")
    if job["exit_code"] != rc:
        problem(f"exit {rc} but ci.json says {job['exit_code']}")
    if expect.get("message") and expect["message"] not in comment:
        problem(f"the comment does not say {expect['message']!r}: {comment[:300]!r}")
    for fn in expect.get("fail", []):
        if cases.get(fn) != "failure":
            problem(f"{fn} is no JUnit failure ({cases.get(fn)}); cases: {cases}")
        if fn not in comment:
            problem(f"the comment does not name {fn}")
    selection = results.get("selection", {}).get("functions")
    if "selected" in expect:
        ids = set(selection) if selection is not None else {f["id"] for f in results["functions"]}
        for fn in expect["selected"]:
            if fn not in ids:
                problem(f"{fn} was not judged (selection {sorted(ids)})")
        for fn in expect.get("not_selected", []):
            if fn in ids:
                problem(f"{fn} was judged, but the change does not affect it (selection {sorted(ids)})")
    if expect.get("nothing_affected"):
        if not job["nothing_affected"] or "nothing affected" not in first:
            problem(f"not reported as nothing affected: {first!r}, ci.json {job['nothing_affected']}")
        if results["functions"]:
            problem("a run with nothing affected has function records")
    for fn, n in (expect.get("points") or {}).items():
        got = dashboard_points((out / "dashboard" / "index.html").read_text(), fn)
        if got != n:
            problem(f"the dashboard's trend of {fn} has {got} points, expected {n}")
    if provider == "github":
        if comment.strip() and comment.strip() not in result["summary"]:
            problem("the job summary (GITHUB_STEP_SUMMARY) does not hold the comment")
        url = job.get("dashboard_url", "")
        expected_url = "https://renderer-org.github.io/renderer/" + (f"pr-{expect['number']}/" if expect.get("number") else "")
        if url != expected_url:
            problem(f"--dashboard-url is {url!r}, expected the Pages page {expected_url!r}")
        pub = result.get("published")
        if pub is not None:
            if expect.get("number") and not any(n == str(expect["number"]) and c == comment for n, c in pub["posted"]):
                problem(f"the comment was not posted on #{expect['number']}: {[(n, len(c)) for n, c in pub['posted']]}")
            if not pub["reported"]:
                problem("no test report from the JUnit")
            pages = scratch_pages_index(result, expect)
            if pages is None:
                problem("the dashboard is not on the gh-pages branch where --dashboard-url points")
    else:
        pages = result.get("pages")
        expected_prefix = f"mr-{expect['number']}" if expect.get("number") else ""
        if pages is None or pages["prefix"] != expected_prefix or not pages["index"].exists():
            problem(f"the pages job did not publish the dashboard under {expected_prefix!r}: {pages}")
        elif job.get("dashboard_url") != pages["url"]:
            problem(f"--dashboard-url {job.get('dashboard_url')!r} is not the page published, {pages['url']!r}")


SCRATCH = [None]
# --shaderconf-args: the workflows' SHADERCONF_ARGS (more options of `shaderconf ci`), also given
# to the baseline update; none by default (ctest gives none).
OVERRIDES = {}


def scratch_pages_index(result, expect):
    s = SCRATCH[0]
    prefix = f"pr-{expect['number']}/" if expect.get("number") else ""
    r = sh(["git", "-C", str(s.origin), "show", f"gh-pages:{prefix}index.html"], check=False)
    return r.stdout if r.returncode == 0 else None


def tightened(baseline_text, function, max_ulp):
    doc = json.loads(baseline_text)
    if doc["functions"][function]["stats"]["max_ulp"] <= max_ulp:
        raise RuntimeError(f"fixture: {function}'s baseline max is not above {max_ulp}")
    doc["functions"][function]["stats"]["max_ulp"] = max_ulp
    return json.dumps(doc, indent=2) + "\n"


def run_cases(scratch, args):
    s = scratch
    s.make()
    providers = []
    if args.github:
        providers.append("github")
    if args.gitlab:
        providers.append("gitlab")
    timings = []

    def job(name, provider, head, base, number, expect):
        # --cases: those cases only, after the push to main that starts the history.
        if args.cases and not name.startswith("main") and not any(c in name for c in args.cases):
            return
        current_case[0] = f"{provider}: {name}"
        print(f"== {current_case[0]}", flush=True)
        t0 = time.monotonic()
        if provider == "github":
            event = "pull_request" if base else "push"
            r = run_github(s, args.github, event, head, base, number, args.github_publish)
        else:
            r = run_gitlab(s, args.gitlab, head, base, number)
        expect = dict(expect, number=number)
        check_outputs(r, expect, provider)
        timings.append((current_case[0], time.monotonic() - t0))

    # The pull requests, each a branch of main with one commit, pushed to the origin.
    def change(branch, message, *edits, start="main"):
        s.branch(branch, start)
        for rel, *how in edits:
            if len(how) == 2:
                s.edit(rel, *how)
            else:  # a function of the file's text
                (s.dev / rel).write_text(how[0]((s.dev / rel).read_text()))
        s.commit(message)
        s.push(branch)

    brdf_glsl = "shaders/pbr/brdf.glsl"
    change("pr/regression", "V_SmithGGX: scaled", (brdf_glsl, "return 0.5 / max(", "return 1.001 * 0.5 / max("))
    change("pr/untested", "sample_env, with no test",
           (brdf_glsl, "vec3 F_Schlick(", "vec3 sample_env(samplerCube env, vec3 dir) {\n"
            "    return texture(env, dir).rgb;\n}\n\nvec3 F_Schlick("))
    change("pr/stage", "forward.frag only", ("shaders/forward.frag", "D_GGX(0.5, 0.5)", "D_GGX(0.25, 0.5)"))
    # V_SmithGGX's recorded max tightened by hand below what the function does.
    change("pr/baseline", "baseline only: V_SmithGGX tightened by hand",
           ("ci/shaderconf/MESA_LLVMPIPE.json", lambda text: tightened(text, "V_SmithGGX", 1)))
    # A branch behind main: it left main before main changed post/noise.glsl.
    change("pr/behind", "D_GGX: a comment", (brdf_glsl, "float D_GGX(", "// The GGX distribution.\nfloat D_GGX("))
    change("main", "noise: a comment, on main after pr/behind left it",
           ("shaders/post/noise.glsl", "float interleaved_gradient_noise(", "// Jimenez 2014.\nfloat interleaved_gradient_noise("))

    brdf = ["D_GGX", "V_SmithGGX", "F_Schlick", "Fd_Lambert"]
    for provider in providers:
        # Each provider from no history at all: a push to main starts one, with one point.
        shutil.rmtree(s.cache, ignore_errors=True)
        job("main, no history yet", provider, "main", None, None,
            {"rc": 0, "selected": brdf + ["interleaved_gradient_noise"], "points": {"V_SmithGGX": 1}})
        job("regression (V_SmithGGX x 1.001), the second run", provider, "pr/regression", "main", 11,
            {"rc": 1, "fail": ["V_SmithGGX"], "selected": brdf, "not_selected": ["interleaved_gradient_noise"],
             "points": {"V_SmithGGX": 2}})
        job("an untested new function", provider, "pr/untested", "main", 12, {"rc": 1, "fail": ["sample_env"], "selected": brdf})
        job("a stage file only", provider, "pr/stage", "main", 13, {"rc": 0, "nothing_affected": True})
        job("the baseline only", provider, "pr/baseline", "main", 14,
            {"rc": 1, "fail": ["V_SmithGGX"], "selected": ["V_SmithGGX"], "not_selected": ["D_GGX", "F_Schlick"]})
        if provider == "github":
            # A target branch the clone does not have: no verdict (exit 2), and every output
            # says so rather than standing green. (GitLab's script fetches the target first,
            # and that fetch fails the job.)
            job("a target branch the clone lacks", provider, "pr/stage", "release/9", 16,
                {"rc": 2, "message": "fetch it"})
        job("a branch behind main", provider, "pr/behind", "main", 15,
            {"rc": 0, "selected": brdf, "not_selected": ["interleaved_gradient_noise"]})
    return timings


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tool", required=True, type=Path)
    ap.add_argument("--source-dir", required=True, type=Path)
    ap.add_argument("--work-dir", required=True, type=Path)
    ap.add_argument("--github")
    ap.add_argument("--github-publish")
    ap.add_argument("--gitlab")
    ap.add_argument("--cases", action="append", default=[], help="run only the cases whose names hold one of these")
    ap.add_argument("--expect-broken", action="append", default=[],
                    help="a planted broken workflow: exit 0 only when each of these cases has a problem")
    ap.add_argument("--shaderconf-args", help="options for every shaderconf command (the workflows' SHADERCONF_ARGS)")
    args = ap.parse_args()
    if args.shaderconf_args:
        OVERRIDES["SHADERCONF_ARGS"] = args.shaderconf_args
    t0 = time.monotonic()
    if args.work_dir.exists():
        shutil.rmtree(args.work_dir)
    args.work_dir.mkdir(parents=True)
    scratch = Scratch(args.work_dir.resolve(), args.tool.resolve(), args.source_dir.resolve())
    SCRATCH[0] = scratch
    timings = run_cases(scratch, args)
    for name, t in timings:
        print(f"  {t:5.1f} s  {name}")
    print(f"total {time.monotonic() - t0:.1f} s")
    if args.expect_broken:
        missed = [c for c in args.expect_broken if not any(c in case for case, _ in problems)]
        for c in missed:
            print(f"the planted broken workflow passed the case {c!r}")
        return 1 if missed else 0
    for case, p in problems:
        print(f"FAILED [{case}]: {p.splitlines()[0]}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
