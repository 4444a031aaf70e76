# A copy of examples/ci/github-actions.yml's commands with a mistyped option and bootstrap
# command: tests/ci/check_workflow.py must refuse it (ctest CiWorkflow.AMistypedCommandIsCaught).
name: wrong
on: pull_request
jobs:
  shaderconf:
    runs-on: ubuntu-latest
    steps:
      - run: .shaderconf/tools/bootstrap bild
      - run: .shaderconf/build/tools/shaderconf gate --untestd --library-root shaders
