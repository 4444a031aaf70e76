#include "harness/compile/includes.h"

#include <cstdlib>
#include <sstream>

namespace sc {

namespace fs = std::filesystem;

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// One directive from one line, or nothing.
std::optional<IncludeDirective> directive_of(const std::string& line, int number) {
  size_t i = 0;
  while (i < line.size() && is_blank(line[i])) ++i;
  if (i >= line.size() || line[i] != '#') return std::nullopt;
  ++i;
  while (i < line.size() && is_blank(line[i])) ++i;
  if (line.compare(i, 7, "include") != 0) return std::nullopt;
  i += 7;
  while (i < line.size() && is_blank(line[i])) ++i;
  if (i >= line.size() || (line[i] != '"' && line[i] != '<')) return std::nullopt;
  const bool local = line[i] == '"';
  const size_t end = line.find(local ? '"' : '>', i + 1);
  if (end == std::string::npos || end == i + 1) return std::nullopt;
  return IncludeDirective{line.substr(i + 1, end - i - 1), local, number};
}

// Directories by their canonical path: git names files by the canonical path of its top, and
// `affected` matches those names against the include graph.
fs::path absolute_normal(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) a = fs::absolute(p, ec);
  return a.lexically_normal();
}

}  // namespace

std::vector<IncludeDirective> include_directives(const std::string& text) {
  std::vector<IncludeDirective> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find("include") == std::string::npos) continue;
    if (auto d = directive_of(line, n)) out.push_back(std::move(*d));
  }
  return out;
}

IncludeResolver::IncludeResolver(fs::path root, std::vector<fs::path> extra) {
  dirs_.push_back(absolute_normal(root));
  for (auto& d : extra)
    if (!d.empty()) dirs_.push_back(absolute_normal(d));
}

std::string IncludeResolver::name_of(const fs::path& absolute) const {
  const fs::path rel = absolute.lexically_relative(root());
  if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return absolute.generic_string();
}

std::optional<IncludeResolver::Resolved> IncludeResolver::resolve(const IncludeDirective& d,
                                                                  const fs::path& includer) const {
  auto found = [&](const fs::path& candidate) -> std::optional<Resolved> {
    std::error_code ec;
    if (!fs::is_regular_file(candidate, ec)) return std::nullopt;
    const fs::path p = candidate.lexically_normal();
    return Resolved{p, name_of(p)};
  };
  const fs::path header(d.header);
  if (header.is_absolute()) return found(header);
  if (d.local && !includer.empty())
    if (auto r = found(includer.parent_path() / header)) return r;
  for (const auto& dir : dirs_)
    if (auto r = found(dir / header)) return r;
  return std::nullopt;
}

std::vector<fs::path> include_path_from_environment() {
  std::vector<fs::path> out;
  const char* e = std::getenv("SHADERCONF_INCLUDE_PATH");
  if (!e) return out;
  std::istringstream in(e);
  for (std::string dir; std::getline(in, dir, ':');)
    if (!dir.empty()) out.emplace_back(dir);
  return out;
}

}  // namespace sc
