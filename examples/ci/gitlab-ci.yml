# The shader-conformance gate of a renderer repository on GitLab CI: shaders in shaders/, the
# committed shaderconf baselines in ci/shaderconf/ (made once with `shaderconf baseline update
# --library-root shaders --baseline ci/shaderconf`, and committed). Copy it into .gitlab-ci.yml
# (or `include:` it).
#
# `shaderconf ci` gates the functions the merge request affects (since its merge-base with the
# target branch; on the default branch, every function) and writes every output into
# shaderconf-out/ whatever the verdict; its exit status is the verdict. The JUnit goes to the
# merge request's test report (artifacts:reports:junit), the dashboard to GitLab Pages (the
# default branch at the site's root, merge request N under mr-N/, where --dashboard-url
# points), and the comment to the merge request where a token is given (SHADERCONF_NOTE_TOKEN,
# a project access token with the api scope, masked). A fork's merge request pipeline runs in
# the fork without the parent's variables: no comment then, and the test report still shows.
#
# ctest runs the `shaderconf` job's script in a scratch repository (tests/ci/run_workflow.py,
# CiWorkflow.*) and checks that it names only options the tool has (tests/ci/check_workflow.py).

variables:
  # The tool at a fixed ref, a tag or a commit SHA (never a branch); the build cache is keyed on it.
  SHADERCONF_REPOSITORY: https://github.com/himalaya/shaderconf.git
  SHADERCONF_REF: v0.5.0
  SHADERCONF_LIBRARY: shaders
  SHADERCONF_BASELINE: ci/shaderconf
  SHADERCONF_ARGS: ""  # more options for `shaderconf ci` (--device NAME, --include-dir DIR, ...)
  GIT_DEPTH: "0"       # the merge-base with the target branch needs the history

stages: [gate, publish]

# Merge requests and the default branch, each with the Pages prefix of its dashboard.
.shaderconf-rules: &shaderconf-rules
  - if: $CI_PIPELINE_SOURCE == "merge_request_event"
    variables:
      PAGES_PREFIX: mr-$CI_MERGE_REQUEST_IID
  - if: $CI_COMMIT_BRANCH == $CI_DEFAULT_BRANCH
    variables:
      PAGES_PREFIX: ""

shaderconf:
  stage: gate
  image: debian:12
  rules: *shaderconf-rules
  cache:
    # The tool's checkout and build, per pinned ref.
    - key: shaderconf-build-$SHADERCONF_REF
      paths: [.shaderconf/]
    # The history of earlier runs, so that the dashboard's trend has points; saved even when
    # the gate fails.
    - key: shaderconf-history
      paths: [.shaderconf-history/]
      when: always
  before_script:
    - apt-get update -qq && apt-get install -y -qq git sudo ca-certificates
    - |
      if [ ! -x .shaderconf/build/tools/shaderconf ]; then
        rm -rf .shaderconf
        git init --quiet .shaderconf
        git -C .shaderconf fetch --quiet --depth 1 "$SHADERCONF_REPOSITORY" "$SHADERCONF_REF"
        git -C .shaderconf checkout --quiet FETCH_HEAD
        .shaderconf/tools/bootstrap build
      fi
  script:
    # The target branch as origin/<target>, which `shaderconf ci` judges the change since.
    - if [ -n "$CI_MERGE_REQUEST_TARGET_BRANCH_NAME" ]; then git fetch --quiet origin "$CI_MERGE_REQUEST_TARGET_BRANCH_NAME"; fi
    - url="${CI_PAGES_URL%/}/${PAGES_PREFIX:+$PAGES_PREFIX/}"
    - >
      .shaderconf/build/tools/shaderconf ci
      --library-root "$SHADERCONF_LIBRARY"
      --baseline "$SHADERCONF_BASELINE"
      --untested
      --history .shaderconf-history/history.sqlite
      --output-dir shaderconf-out
      --dashboard-url "$url"
      $SHADERCONF_ARGS
  artifacts:
    when: always
    expose_as: shaderconf
    paths: [shaderconf-out/]
    reports:
      junit: shaderconf-out/junit.xml

# The dashboard, whatever the gate's verdict (`when` in the rules: GitLab refuses a job-level
# `when` beside `rules`).
pages:
  stage: publish
  image: debian:12
  rules:
    - if: $CI_PIPELINE_SOURCE == "merge_request_event"
      variables:
        PAGES_PREFIX: mr-$CI_MERGE_REQUEST_IID
      when: always
    - if: $CI_COMMIT_BRANCH == $CI_DEFAULT_BRANCH
      variables:
        PAGES_PREFIX: ""
      when: always
  needs: [shaderconf]
  script:
    - mkdir -p public && cp -R shaderconf-out/dashboard/. public/
  pages:
    path_prefix: "$PAGES_PREFIX"
  artifacts:
    paths: [public]

# The sticky comment: the note of an earlier push (found by its first line's marker) is
# replaced, else one is added. Needs SHADERCONF_NOTE_TOKEN; without it (a fork) it does nothing.
comment:
  stage: publish
  image: debian:12
  needs: [shaderconf]
  allow_failure: true
  rules:
    - if: $CI_PIPELINE_SOURCE == "merge_request_event" && $SHADERCONF_NOTE_TOKEN
      when: always
  script:
    - apt-get update -qq && apt-get install -y -qq curl python3 ca-certificates
    - |
      api="$CI_API_V4_URL/projects/$CI_PROJECT_ID/merge_requests/$CI_MERGE_REQUEST_IID/notes"
      body=$(python3 -c 'import json,sys; print(json.dumps({"body": "<!-- shaderconf -->\n" + open(sys.argv[1]).read()}))' shaderconf-out/comment.md)
      note=$(curl -sf --header "PRIVATE-TOKEN: $SHADERCONF_NOTE_TOKEN" "$api?per_page=100" |
             python3 -c 'import json,sys; print(next((str(n["id"]) for n in json.load(sys.stdin) if n["body"].startswith("<!-- shaderconf -->")), ""))')
      if [ -n "$note" ]; then method=PUT; api="$api/$note"; else method=POST; fi
      curl -sf --request "$method" --header "PRIVATE-TOKEN: $SHADERCONF_NOTE_TOKEN" \
        --header "Content-Type: application/json" --data "$body" "$api" > /dev/null
