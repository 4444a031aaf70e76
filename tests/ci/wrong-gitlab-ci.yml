# A copy of examples/ci/gitlab-ci.yml's command with two mistyped options, one of them inside a
# shell expansion: tests/ci/check_workflow.py must refuse it (ctest CiWorkflow.AMistypedGitlabCommandIsCaught).
shaderconf:
  script:
    - url="$CI_PAGES_URL/"
    - .shaderconf/build/tools/shaderconf ci --output-dri shaderconf-out ${url:+--dashbord-url "$url"}
