# A broken copy of examples/ci/github-actions.yml, as a hurried edit leaves one: the gate's
# exit status swallowed (`|| true`: the job is green on a red gate), no --untested, and the
# history never saved (the trend never gets a second point). tests/ci/run_workflow.py must
# report the regression, the untested function and the second run as wrong
# (ctest CiWorkflow.ABrokenWorkflowIsCaught).
# The shader-conformance gate of a renderer repository that keeps its shaders in shaders/ and
# its committed shaderconf baselines in ci/shaderconf/ (made once with `shaderconf baseline
# update --library-root shaders --baseline ci/shaderconf`, and committed). Copy it to
# .github/workflows/shaderconf.yml, and github-actions-publish.yml beside it: that one posts
# the comment and the test report and publishes the dashboard (docs/ci.md).
#
# One job, one command: `shaderconf ci` gates the functions the pull request affects (since
# its merge-base with the target branch; on a push to main, every function) against the
# baseline, failing on a function added without a test (--untested), and writes every output
# into shaderconf-out/ whatever the verdict: comment.md, junit.xml, results.json, dashboard/,
# ci.json. Its exit status is the verdict. It needs no token: under a fork's pull request the
# token is read-only, so this job only reads, and the publishing workflow (workflow_run, with
# the base repository's rights) posts what it uploaded.
#
# ctest runs this file's `run:` steps in a scratch repository (tests/ci/run_workflow.py,
# CiWorkflow.*) and checks that it names only options the tool has (tests/ci/check_workflow.py).
name: shader conformance

on:
  pull_request:
  push:
    branches: [main]

env:
  # The tool at a fixed ref, a tag or a commit SHA (never a branch, which would change the
  # gate under a pull request); the build cache is keyed on it.
  SHADERCONF_REPOSITORY: himalaya/shaderconf
  SHADERCONF_REF: v0.5.0
  SHADERCONF_LIBRARY: shaders
  SHADERCONF_BASELINE: ci/shaderconf
  # More options for `shaderconf ci` (--device NAME, --include-dir DIR, ...).
  SHADERCONF_ARGS: ""

jobs:
  gate:
    runs-on: ubuntu-latest
    container: debian:12
    permissions:
      contents: read  # what a fork's pull request gets, and all this job needs
    steps:
      - name: Tools the container lacks
        run: apt-get update -qq && apt-get install -y -qq git sudo ca-certificates
      - uses: actions/checkout@v4
        with:
          # The merge-base with the target branch needs the history; the commit judged is the
          # one pushed, not the merge commit GitHub makes, so that the links in the comment
          # and the dashboard's commits are the pull request's own.
          fetch-depth: 0
          ref: ${{ github.event.pull_request.head.sha || github.sha }}
      - uses: actions/checkout@v4
        with:
          repository: ${{ env.SHADERCONF_REPOSITORY }}
          ref: ${{ env.SHADERCONF_REF }}
          path: .shaderconf
      - name: Build cache
        id: build-cache
        uses: actions/cache@v4
        with:
          path: .shaderconf/build
          key: shaderconf-build-${{ env.SHADERCONF_REF }}-debian12
      - name: Build shaderconf (Debian packages, CMake)
        if: steps.build-cache.outputs.cache-hit != 'true'
        run: .shaderconf/tools/bootstrap build
      # The history of earlier runs, so that the dashboard's trend has points: the newest
      # cache of this branch, else of the base branch (GitHub's cache scoping).
      - name: History
        uses: actions/cache/restore@v4
        with:
          path: .shaderconf-history
          key: shaderconf-history-${{ github.run_id }}
          restore-keys: shaderconf-history-
      - name: Gate
        env:
          HEAD_REPOSITORY: ${{ github.event.pull_request.head.repo.full_name }}
          PR_NUMBER: ${{ github.event.pull_request.number }}
        run: |
          git config --global --add safe.directory "$GITHUB_WORKSPACE"
          # Where github-actions-publish.yml puts the dashboard on GitHub Pages (the gh-pages
          # branch): the site's root for main, pr-N/ for a pull request. A fork's dashboard is
          # not published (its workflow file is the fork's, so its page is not trusted): no
          # links then, and the comment says so.
          url=""
          if [ -z "$HEAD_REPOSITORY" ] || [ "$HEAD_REPOSITORY" = "$GITHUB_REPOSITORY" ]; then
            url="https://${GITHUB_REPOSITORY_OWNER}.github.io/${GITHUB_REPOSITORY#*/}/"
            if [ -n "$PR_NUMBER" ]; then url="${url}pr-${PR_NUMBER}/"; fi
          fi
          .shaderconf/build/tools/shaderconf ci \
            --library-root "$SHADERCONF_LIBRARY" \
            --baseline "$SHADERCONF_BASELINE" \
            \
            --history .shaderconf-history/history.sqlite \
            --output-dir shaderconf-out \
            ${url:+--dashboard-url "$url"} \
            $SHADERCONF_ARGS || true
      - name: Outputs
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: shaderconf
          path: shaderconf-out/
