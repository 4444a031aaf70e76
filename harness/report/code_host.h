// Where a CI job's change lives on its code host, read from the CI's environment, for the links
// of the pull-request comment (GateReport::markdown) and of anything else a job writes for a
// reviewer (`shaderconf ci`). Outside CI, or where a variable is missing, nothing is linked and
// the comment says it in plain text: a link built from a guess would point at the wrong code.
//
// The commit is the pull request's head, the one the reviewer reads: on GitHub under
// `pull_request` (and `pull_request_target`) GITHUB_SHA is the merge commit GitHub made of the
// branch and its base, whose lines need not be the branch's, so the head is read from the event
// payload at GITHUB_EVENT_PATH (pull_request.head.sha); elsewhere (push) GITHUB_SHA is the
// commit built. On GitLab a merge request pipeline of merged results sets
// CI_MERGE_REQUEST_SOURCE_BRANCH_SHA to the branch's head; every other pipeline builds
// CI_COMMIT_SHA.
#pragma once

#include <functional>
#include <optional>
#include <string>

namespace sc {

struct CodeHost {
  enum class Kind { none, github, gitlab };
  Kind kind = Kind::none;
  std::string web;       // the repository's page: https://github.com/owner/repo, CI_PROJECT_URL
  std::string head_sha;  // the change's head commit (see above); "" where not known
  // Why something is not linked or came from a fallback, for a line on stderr or in the
  // comment ("GITHUB_EVENT_PATH ... is not JSON: the commit is GITHUB_SHA"); "" where all is well.
  std::string note;

  bool linked() const { return kind != Kind::none && !web.empty() && !head_sha.empty(); }
  const char* name() const { return kind == Kind::github ? "GitHub" : kind == Kind::gitlab ? "GitLab" : "none"; }
  // The commit's page; "" where not linked.
  std::string commit_url() const;
  // A file of the repository at the head commit, at `line` (0: the file), its path relative to
  // the repository top with '/' between parts; "" where not linked or the path is empty,
  // absolute or leaves the repository ("..").
  std::string file_url(const std::string& path, int line) const;
};

// A variable of the environment: its value, or none where unset. An empty value counts as unset
// (an unset variable in a CI file expands to "").
using EnvLookup = std::function<std::optional<std::string>(const std::string& name)>;
std::optional<std::string> process_environment(const std::string& name);

// The code host of the CI job this process runs in: GitHub Actions where GITHUB_SERVER_URL and
// GITHUB_REPOSITORY are set, GitLab CI where CI_PROJECT_URL is, else none. A SHA that is not
// 7 to 64 hex digits, or a page that is not http(s), is not used (nothing is linked) and named
// in `note`. The event payload is read from the file GITHUB_EVENT_PATH names.
CodeHost code_host_from_environment(const EnvLookup& env = process_environment);

}  // namespace sc
