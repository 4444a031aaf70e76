// The id of a function's panel on the dashboard, which the gate's comment links to
// (dashboard_url + "#" + dashboard_anchor(id)): one definition for the page that carries it and
// the text that points at it.
#pragma once

#include <cctype>
#include <string>

namespace sc {

inline std::string dashboard_anchor(const std::string& function_id) {  // "fn-D_GGX"
  std::string a = "fn-";
  for (char c : function_id) a += std::isalnum((unsigned char)c) || c == '_' || c == '-' ? c : '_';
  return a;
}

}  // namespace sc
