// What a CI job's environment says about the change it judges: which branch a pull (merge)
// request targets, the commit its author pushed, its branch and number, whether it comes from
// a fork, and the run's page. Read from the variables the two hosts set (GitHub Actions:
// GITHUB_* and the event payload at GITHUB_EVENT_PATH; GitLab CI: CI_*), so that `shaderconf
// ci` needs no option for them and no token at all.
//
// Why the event payload on GitHub: under `pull_request` GITHUB_SHA is the merge commit GitHub
// made of the pull request and its base (refs/pull/N/merge), which no one pushed; the commit
// pushed is pull_request.head.sha, in the payload only, as are the number and the head's
// repository (a fork's differs from the base's). GITHUB_BASE_REF "is only set when the event
// that triggers a workflow run is either pull_request or pull_request_target"
// (docs.github.com, "Variables reference"). GitLab's merge request pipelines set
// CI_MERGE_REQUEST_* (docs.gitlab.com, "Predefined CI/CD variables reference");
// CI_MERGE_REQUEST_SOURCE_BRANCH_SHA is the head in merged-results pipelines only (empty
// otherwise, where CI_COMMIT_SHA is the head).
#pragma once

#include <functional>
#include <string>

namespace sc {

struct CiEnvironment {
  std::string provider;        // "github", "gitlab"; "" outside CI (or a CI this does not know)
  std::string event;           // GITHUB_EVENT_NAME, CI_PIPELINE_SOURCE
  std::string base_branch;     // the branch a pull/merge request targets; "" for a push
  std::string head_sha;        // the commit pushed (a pull request's head, not its merge commit)
  std::string branch;          // a pull request's head branch, else the branch pushed
  std::string change_request;  // "17": the pull request's number, the merge request's IID; "" for a push
  bool fork = false;           // the change comes from another repository: its token is read-only
  std::string run_url;         // the run's page, where the log is

  bool in_change_request() const { return !base_branch.empty(); }
};

// getenv unless `env` is given (tests hand in a map). An empty variable is as if unset.
CiEnvironment ci_environment(const std::function<const char*(const char*)>& env = {});

}  // namespace sc
