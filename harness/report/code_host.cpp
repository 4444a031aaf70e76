#include "harness/report/code_host.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace sc {

namespace {

bool is_sha(const std::string& s) {
  return s.size() >= 7 && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) { return std::isxdigit((unsigned char)c); });
}

bool is_web_page(const std::string& s) { return s.rfind("https://", 0) == 0 || s.rfind("http://", 0) == 0; }

std::string without_trailing_slash(std::string s) {
  while (!s.empty() && s.back() == '/') s.pop_back();
  return s;
}

// A path for a URL: each byte but the unreserved ones (RFC 3986) and '/' percent-encoded, so
// that a file named "a b#c.glsl" does not end the path at '#'.
std::string url_path(const std::string& path) {
  std::string out;
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      out += char(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

// pull_request.head.sha of a GitHub event payload; none where the event has no pull request
// (a push), and a note where the file cannot be read as the payload.
std::optional<std::string> github_head(const std::string& event_path, std::string& note) {
  std::ifstream in(event_path);
  if (!in) {
    note = "GITHUB_EVENT_PATH " + event_path + " cannot be read: the commit linked is GITHUB_SHA";
    return std::nullopt;
  }
  const nlohmann::json event = nlohmann::json::parse(in, nullptr, false);
  if (event.is_discarded() || !event.is_object()) {
    note = "GITHUB_EVENT_PATH " + event_path + " is not a JSON event: the commit linked is GITHUB_SHA";
    return std::nullopt;
  }
  const auto pr = event.find("pull_request");
  if (pr == event.end() || !pr->is_object()) return std::nullopt;
  const auto head = pr->find("head");
  if (head == pr->end() || !head->is_object()) return std::nullopt;
  const auto sha = head->find("sha");
  if (sha == head->end() || !sha->is_string()) return std::nullopt;
  return sha->get<std::string>();
}

}  // namespace

std::optional<std::string> process_environment(const std::string& name) {
  const char* v = std::getenv(name.c_str());
  if (!v || !*v) return std::nullopt;
  return std::string(v);
}

std::string CodeHost::commit_url() const {
  if (!linked()) return {};
  return web + (kind == Kind::gitlab ? "/-/commit/" : "/commit/") + head_sha;
}

std::string CodeHost::file_url(const std::string& path, int line) const {
  if (!linked() || path.empty() || path.front() == '/') return {};
  std::istringstream parts(path);
  for (std::string part; std::getline(parts, part, '/');)
    if (part == "..") return {};
  std::string url = web + (kind == Kind::gitlab ? "/-/blob/" : "/blob/") + head_sha + "/" + url_path(path);
  if (line > 0) url += "#L" + std::to_string(line);
  return url;
}

CodeHost code_host_from_environment(const EnvLookup& env) {
  const auto get = [&](const char* name) {
    const auto v = env(name);
    return v && !v->empty() ? *v : std::string();
  };
  CodeHost h;
  std::string sha;
  if (const std::string server = get("GITHUB_SERVER_URL"), repo = get("GITHUB_REPOSITORY"); !server.empty() && !repo.empty()) {
    h.kind = CodeHost::Kind::github;
    h.web = without_trailing_slash(server) + "/" + repo;
    std::optional<std::string> head;
    if (const std::string event = get("GITHUB_EVENT_PATH"); !event.empty()) head = github_head(event, h.note);
    sha = head ? *head : get("GITHUB_SHA");
  } else if (const std::string project = get("CI_PROJECT_URL"); !project.empty()) {
    h.kind = CodeHost::Kind::gitlab;
    h.web = without_trailing_slash(project);
    sha = get("CI_MERGE_REQUEST_SOURCE_BRANCH_SHA");
    if (sha.empty()) sha = get("CI_COMMIT_SHA");
  } else {
    return h;
  }
  if (!is_web_page(h.web)) {
    h.note = std::string(h.name()) + "'s repository page '" + h.web + "' is not an http(s) URL: nothing is linked";
    h.web.clear();
  }
  if (sha.empty()) {
    if (h.note.empty()) h.note = std::string("no commit in the ") + h.name() + " environment: nothing is linked";
  } else if (!is_sha(sha)) {
    h.note = "the commit '" + sha.substr(0, 80) + "' of the " + h.name() + " environment is not a SHA: nothing is linked";
  } else {
    h.head_sha = sha;
  }
  return h;
}

}  // namespace sc
