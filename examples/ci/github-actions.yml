# A pull-request gate for a renderer repository that keeps its shaders in shaders/ and its
# committed shaderconf baselines in ci/shaderconf/ (create them once with the same commands,
# `baseline update`, and commit them). Copy it to .github/workflows/shaderconf.yml.
#
# What it does, with the commands the shaderconf README documents:
#   1. builds shaderconf on Debian 12 (tools/bootstrap build: the Debian packages, then CMake)
#   2. gates the functions the change affects (gate --since the target branch) against the
#      committed baseline of the driver (lavapipe here), failing on a function added without
#      a test too (--untested)
#   3. posts the Markdown as the pull-request comment, and uploads the results file, JUnit
#      and the dashboard as artifacts, whether the gate passed or not
# tests/ci/check_workflow.py (ctest CiWorkflow.*) checks that this file parses and names only
# subcommands and options that exist.
name: shader conformance

on:
  pull_request:
    paths: ["shaders/**", "ci/shaderconf/**"]

jobs:
  shaderconf:
    runs-on: ubuntu-latest
    container: debian:12
    permissions:
      contents: read
      pull-requests: write
    steps:
      - name: Tools the container lacks
        run: apt-get update -qq && apt-get install -y -qq git sudo ca-certificates
      - uses: actions/checkout@v4
        with:
          fetch-depth: 0  # gate --since needs the target branch's history
      - uses: actions/checkout@v4
        with:
          repository: himalaya/shaderconf
          path: .shaderconf
      - name: Build shaderconf (Debian packages, CMake)
        run: .shaderconf/tools/bootstrap build
      - name: Gate the affected functions
        run: |
          git config --global --add safe.directory "$GITHUB_WORKSPACE"
          .shaderconf/build/tools/shaderconf gate \
            --since "origin/${{ github.base_ref }}" \
            --library-root shaders \
            --baseline ci/shaderconf \
            --untested \
            --output results.json \
            --junit junit.xml \
            --history history.sqlite \
            --markdown comment.md \
            --dashboard-url "https://ci.example.com/${{ github.run_id }}/dashboard/index.html"
      - name: Dashboard
        if: always()
        run: .shaderconf/build/tools/shaderconf dashboard --history history.sqlite --output dashboard
      - name: Pull-request comment
        if: always() && hashFiles('comment.md') != ''
        uses: marocchino/sticky-pull-request-comment@v2
        with:
          path: comment.md
      - name: Artifacts
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: shaderconf
          path: |
            results.json
            junit.xml
            dashboard/
