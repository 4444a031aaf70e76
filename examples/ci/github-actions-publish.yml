# Publishes what the gate (github-actions.yml, "shader conformance") uploaded: the sticky
# pull-request comment, the JUnit as a check run, and the dashboard on GitHub Pages. Copy it to
# .github/workflows/shaderconf-publish.yml.
#
# Why a second workflow: a pull request from a fork runs the gate with a read-only token, which
# can post no comment and no check. A workflow_run workflow runs after it in the base
# repository, with the rights below, and never checks out or runs the pull request's code: it
# reads the gate's files only. The comment is the tool's Markdown (every value from the
# documents escaped); the pull request's number comes from ci.json and must be digits.
#
# The dashboard goes to the gh-pages branch (Settings > Pages: deploy from the branch gh-pages;
# create it once, e.g. `git switch --orphan gh-pages && git commit --allow-empty -m pages &&
# git push origin gh-pages`): main's at the site's root, pull request N's under pr-N/, where
# the gate's --dashboard-url points. Only the pages of this repository's own branches are
# published: a fork's gate ran the fork's workflow file, so its HTML is not trusted.
name: shader conformance, published

on:
  workflow_run:
    workflows: [shader conformance]
    types: [completed]

# One publisher at a time: two pushes to gh-pages at once would refuse the second.
concurrency:
  group: shaderconf-publish
  cancel-in-progress: false

permissions:
  actions: read         # the gate's artifact
  checks: write         # the test report
  contents: write       # the gh-pages branch
  pull-requests: write  # the comment

jobs:
  publish:
    runs-on: ubuntu-latest
    if: github.event.workflow_run.conclusion == 'success' || github.event.workflow_run.conclusion == 'failure'
    steps:
      - uses: actions/download-artifact@v4
        with:
          name: shaderconf
          path: shaderconf-out
          run-id: ${{ github.event.workflow_run.id }}
          github-token: ${{ github.token }}
      - name: The pull request and whether its pages are trusted
        id: job
        env:
          HEAD_REPOSITORY: ${{ github.event.workflow_run.head_repository.full_name }}
        run: |
          number=$(python3 -c 'import json; print(json.load(open("shaderconf-out/ci.json"))["ci"]["change_request"])')
          case "$number" in *[!0-9]*) echo "not a pull request number: $number"; exit 1;; esac
          echo "number=$number" >> "$GITHUB_OUTPUT"
          if [ "$HEAD_REPOSITORY" = "$GITHUB_REPOSITORY" ]; then echo "trusted=true" >> "$GITHUB_OUTPUT"; fi
          if [ -n "$number" ]; then echo "prefix=pr-$number/" >> "$GITHUB_OUTPUT"; fi
      - name: Comment
        if: steps.job.outputs.number != ''
        uses: marocchino/sticky-pull-request-comment@v2
        with:
          header: shaderconf
          number: ${{ steps.job.outputs.number }}
          path: shaderconf-out/comment.md
      # From the artifact itself, so that the check run lands on the gate's commit (a
      # workflow_run job's own checkout is the default branch's).
      - name: Test report
        uses: dorny/test-reporter@v1
        with:
          artifact: shaderconf
          name: shaderconf gate
          path: junit.xml
          reporter: java-junit
      - uses: actions/checkout@v4
        if: steps.job.outputs.trusted == 'true'
        with:
          ref: gh-pages
          path: pages
      - name: Dashboard to GitHub Pages
        if: steps.job.outputs.trusted == 'true'
        env:
          PREFIX: ${{ steps.job.outputs.prefix }}
        run: |
          dest="pages/${PREFIX}"
          mkdir -p "$dest"
          # Replaces this page and its images only: the root's page leaves pr-*/ standing.
          rm -rf "$dest/index.html" "$dest/golden"
          cp -R shaderconf-out/dashboard/. "$dest/"
          git -C pages add -A
          git -C pages -c user.name="shaderconf" -c user.email="shaderconf@users.noreply.github.com" \
            commit --quiet -m "shaderconf dashboard: ${PREFIX:-main}" || echo "dashboard unchanged"
          git -C pages push --quiet origin HEAD:gh-pages
