#include "harness/report/ci_env.h"

#include <cstdlib>
#include <fstream>

#include <nlohmann/json.hpp>

namespace sc {

namespace {

using Env = std::function<const char*(const char*)>;

std::string var(const Env& env, const char* name) {
  const char* v = env ? env(name) : std::getenv(name);
  return v ? std::string(v) : std::string();
}

// A string at a JSON pointer of the event payload, "" where it is not one.
std::string at(const nlohmann::json& doc, const char* pointer) {
  const auto p = nlohmann::json::json_pointer(pointer);
  return doc.is_object() && doc.contains(p) && doc.at(p).is_string() ? doc.at(p).get<std::string>() : std::string();
}

void from_github(const Env& env, CiEnvironment& ci) {
  ci.provider = "github";
  ci.event = var(env, "GITHUB_EVENT_NAME");
  ci.base_branch = var(env, "GITHUB_BASE_REF");
  const std::string server = var(env, "GITHUB_SERVER_URL"), repo = var(env, "GITHUB_REPOSITORY");
  if (const std::string run = var(env, "GITHUB_RUN_ID"); !server.empty() && !repo.empty() && !run.empty())
    ci.run_url = server + "/" + repo + "/actions/runs/" + run;
  // The payload, null where it cannot be read: the variables still hold.
  nlohmann::json event;
  if (const std::string path = var(env, "GITHUB_EVENT_PATH"); !path.empty())
    if (std::ifstream in(path); in) event = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  ci.head_sha = at(event, "/pull_request/head/sha");
  if (ci.head_sha.empty()) ci.head_sha = var(env, "GITHUB_SHA");
  ci.branch = var(env, "GITHUB_HEAD_REF");
  if (ci.branch.empty()) ci.branch = var(env, "GITHUB_REF_NAME");
  const auto number = nlohmann::json::json_pointer("/pull_request/number");
  if (event.is_object() && event.contains(number) && event.at(number).is_number_integer())
    ci.change_request = std::to_string(event.at(number).get<long long>());
  const std::string head_repo = at(event, "/pull_request/head/repo/full_name");
  ci.fork = !head_repo.empty() && !repo.empty() && head_repo != repo;
}

void from_gitlab(const Env& env, CiEnvironment& ci) {
  ci.provider = "gitlab";
  ci.event = var(env, "CI_PIPELINE_SOURCE");
  ci.base_branch = var(env, "CI_MERGE_REQUEST_TARGET_BRANCH_NAME");
  ci.head_sha = var(env, "CI_MERGE_REQUEST_SOURCE_BRANCH_SHA");
  if (ci.head_sha.empty()) ci.head_sha = var(env, "CI_COMMIT_SHA");
  ci.branch = var(env, "CI_MERGE_REQUEST_SOURCE_BRANCH_NAME");
  if (ci.branch.empty()) ci.branch = var(env, "CI_COMMIT_REF_NAME");
  ci.change_request = var(env, "CI_MERGE_REQUEST_IID");
  const std::string source = var(env, "CI_MERGE_REQUEST_SOURCE_PROJECT_ID"), target = var(env, "CI_MERGE_REQUEST_PROJECT_ID");
  ci.fork = !source.empty() && !target.empty() && source != target;
  ci.run_url = var(env, "CI_JOB_URL");
}

}  // namespace

CiEnvironment ci_environment(const Env& env) {
  CiEnvironment ci;
  if (var(env, "GITHUB_ACTIONS") == "true")
    from_github(env, ci);
  else if (var(env, "GITLAB_CI") == "true")
    from_gitlab(env, ci);
  return ci;
}

}  // namespace sc
