#include "harness/mutate/mutate.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>

namespace sc {

namespace {

bool ident_start(char c) { return std::isalpha((unsigned char)c) || c == '_'; }
bool ident_char(char c) { return std::isalnum((unsigned char)c) || c == '_'; }
bool digit(char c) { return std::isdigit((unsigned char)c) != 0; }

const char* const kOps3[] = {"<<=", ">>="};
const char* const kOps2[] = {"<=", ">=", "==", "!=", "&&", "||", "^^", "++", "--", "+=", "-=",
                             "*=", "/=", "%=", "&=", "|=", "^=", "<<", ">>"};

bool is(const std::vector<GlslToken>& t, size_t i, const char* text) { return i < t.size() && t[i].text == text; }

// Whether the token before `k` ends an operand, so that t[k] is a binary operator (`a - b`,
// not `return -b` or `(-b)`).
bool after_operand(const std::vector<GlslToken>& t, size_t k) {
  if (k == 0) return false;
  const GlslToken& p = t[k - 1];
  if (p.kind == GlslToken::number) return true;
  if (p.kind == GlslToken::identifier) return p.text != "return" && p.text != "else" && p.text != "case";
  return p.text == ")" || p.text == "]";
}

// The token index of the bracket that closes the one at `open` ('(' or '{'), or t.size().
size_t closing(const std::vector<GlslToken>& t, size_t open) {
  const std::string o = t[open].text, c = o == "(" ? ")" : o == "{" ? "}" : "]";
  int depth = 0;
  for (size_t i = open; i < t.size(); ++i) {
    if (t[i].text == o) ++depth;
    else if (t[i].text == c && --depth == 0) return i;
  }
  return t.size();
}

// The top-level arguments of the call whose '(' is at `open`: [first, last) token ranges.
std::vector<std::pair<size_t, size_t>> arguments(const std::vector<GlslToken>& t, size_t open, size_t close) {
  std::vector<std::pair<size_t, size_t>> args;
  if (close == open + 1) return args;
  int depth = 0;
  size_t start = open + 1;
  for (size_t i = open + 1; i < close; ++i) {
    const std::string& s = t[i].text;
    if (s == "(" || s == "[" || s == "{") ++depth;
    else if (s == ")" || s == "]" || s == "}") --depth;
    else if (s == "," && depth == 0) {
      args.push_back({start, i});
      start = i + 1;
    }
  }
  args.push_back({start, close});
  return args;
}

std::string swizzle_swap(const std::string& s) {
  static const std::string sets[] = {"xyzw", "rgba", "stpq"};
  for (const auto& set : sets)
    if (s.size() <= 4 && s.find_first_not_of(set) == std::string::npos) {
      std::string out = s;
      out[0] = out[0] == set[0] ? set[1] : set[0];
      return out;
    }
  return {};
}

// A float literal's text for `v`, in the suffix of the original.
std::string float_text(double v, const std::string& suffix) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // "n": inf, nan never arise here
  return s + suffix;
}

}  // namespace

std::vector<GlslToken> glsl_tokens(const std::string& t) {
  std::vector<GlslToken> out;
  size_t i = 0;
  int line = 1;
  bool line_start = true;
  while (i < t.size()) {
    const char c = t[i], n = i + 1 < t.size() ? t[i + 1] : '\0';
    if (c == '\n') {
      ++line, ++i, line_start = true;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
      continue;
    }
    if (c == '/' && n == '/') {
      while (i < t.size() && t[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && n == '*') {
      i += 2;
      while (i + 1 < t.size() && !(t[i] == '*' && t[i + 1] == '/')) line += t[i++] == '\n';
      i += 2;
      continue;
    }
    if (c == '#' && line_start) {  // a preprocessor line, with its continuations
      while (i < t.size() && t[i] != '\n') {
        if (t[i] == '\\' && i + 1 < t.size() && t[i + 1] == '\n') ++line, ++i;
        ++i;
      }
      continue;
    }
    line_start = false;
    GlslToken tok;
    tok.offset = i;
    tok.line = line;
    if (ident_start(c)) {
      while (i < t.size() && ident_char(t[i])) ++i;
      tok.kind = GlslToken::identifier;
    } else if (digit(c) || (c == '.' && digit(n))) {
      tok.kind = GlslToken::number;
      if (c == '0' && (n == 'x' || n == 'X')) {
        i += 2;
        while (i < t.size() && std::isxdigit((unsigned char)t[i])) ++i;
      } else {
        while (i < t.size() && digit(t[i])) ++i;
        if (i < t.size() && t[i] == '.') {
          ++i;
          while (i < t.size() && digit(t[i])) ++i;
        }
        if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
          size_t j = i + 1;
          if (j < t.size() && (t[j] == '+' || t[j] == '-')) ++j;
          if (j < t.size() && digit(t[j])) {
            i = j;
            while (i < t.size() && digit(t[i])) ++i;
          }
        }
      }
      while (i < t.size() && (t[i] == 'u' || t[i] == 'U' || t[i] == 'f' || t[i] == 'F' || t[i] == 'l' || t[i] == 'L')) ++i;
    } else {
      size_t len = 1;
      for (const char* op : kOps3)
        if (t.compare(i, 3, op) == 0) len = 3;
      if (len == 1)
        for (const char* op : kOps2)
          if (t.compare(i, 2, op) == 0) len = 2;
      i += len;
    }
    tok.text = t.substr(tok.offset, i - tok.offset);
    out.push_back(std::move(tok));
  }
  return out;
}

std::vector<GlslFunction> glsl_functions(const std::vector<GlslToken>& t, const std::string& file) {
  std::vector<GlslFunction> out;
  int depth = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i].text == "}") {
      --depth;
      continue;
    }
    if (t[i].text != "{") continue;
    if (depth != 0 || i == 0 || t[i - 1].text != ")") {
      ++depth;  // a block, struct or initialiser
      continue;
    }
    // `name(...) {`: back to the '(' that matches the ')'.
    size_t j = i - 1;
    for (int pd = 0;; --j) {
      if (t[j].text == ")") ++pd;
      else if (t[j].text == "(" && --pd == 0) break;
      if (j == 0) break;
    }
    const size_t close = closing(t, i);
    if (j > 0 && t[j - 1].kind == GlslToken::identifier) {
      GlslFunction f;
      f.name = t[j - 1].text;
      f.file = file;
      f.line = t[j - 1].line;
      f.body_begin = i + 1;
      f.body_end = close;
      for (size_t k = i + 1; k < close; ++k)
        if (t[k].kind == GlslToken::identifier && is(t, k + 1, "(") && t[k].text != "if" && t[k].text != "for" &&
            t[k].text != "while" && t[k].text != "switch" && t[k].text != "return")
          f.calls.insert(t[k].text);
      out.push_back(std::move(f));
    }
    i = close;  // depth stays 0 after the body's closing brace
  }
  return out;
}

std::string Mutant::describe() const {
  return file + ":" + std::to_string(line) + " " + function + ": " + op + " `" + before + "` -> `" + after + "`";
}

std::vector<Mutant> mutants_of(const std::string& text, const std::string& file) {
  const auto t = glsl_tokens(text);
  std::vector<Mutant> out;
  for (const auto& fn : glsl_functions(t, file)) {
    std::map<std::string, int> ordinal;
    auto add = [&](const char* op, size_t first_tok, size_t end_offset, const std::string& after) {
      Mutant m;
      m.file = file;
      m.function = fn.name;
      m.op = op;
      m.line = t[first_tok].line;
      m.offset = t[first_tok].offset;
      m.length = end_offset - m.offset;
      m.before = text.substr(m.offset, m.length);
      m.after = after;
      if (m.before == m.after) return;
      const std::string change = fn.name + "|" + op + "|" + m.before + " -> " + after;
      m.key = change + "|" + std::to_string(ordinal[change]++);
      out.push_back(std::move(m));
    };
    auto end_of = [&](size_t k) { return t[k].offset + t[k].text.size(); };
    auto text_of = [&](size_t first, size_t last) {  // tokens [first, last)
      return first < last ? text.substr(t[first].offset, end_of(last - 1) - t[first].offset) : std::string();
    };
    for (size_t k = fn.body_begin; k < fn.body_end; ++k) {
      const std::string& s = t[k].text;
      static const std::map<std::string, std::string> arith = {{"+", "-"}, {"-", "+"}, {"*", "/"}, {"/", "*"},
                                                               {"+=", "-="}, {"-=", "+="}, {"*=", "/="}, {"/=", "*="}};
      static const std::map<std::string, std::vector<std::string>> relational = {
          {"<", {"<=", ">"}}, {"<=", {"<", ">="}}, {">", {">=", "<"}}, {">=", {">", "<="}}, {"==", {"!="}}, {"!=", {"=="}}};
      if (const auto a = arith.find(s); a != arith.end() && (s.size() == 2 || after_operand(t, k)))
        add("arith", k, end_of(k), a->second);
      if (const auto r = relational.find(s); r != relational.end())
        for (const auto& to : r->second) add("relational", k, end_of(k), to);
      if (s == "&&" || s == "||") add("logical", k, end_of(k), s == "&&" ? "||" : "&&");

      if (t[k].kind == GlslToken::number) {
        const bool hex = s.size() > 1 && (s[1] == 'x' || s[1] == 'X');
        const size_t suffix_at = s.find_first_of(hex ? "uU" : "uUfFlL");
        const std::string digits = s.substr(0, suffix_at), suffix = suffix_at == std::string::npos ? "" : s.substr(suffix_at);
        if (!hex && digits.find_first_of(".eE") != std::string::npos) {
          const double v = std::strtod(digits.c_str(), nullptr);
          if (v != 0) add("constant", k, end_of(k), float_text(v * (1 + 1.0 / 64), suffix));
          add("constant", k, end_of(k), float_text(v + 1, suffix));
        } else {
          const unsigned long long v = std::strtoull(digits.c_str(), nullptr, 0);
          add("constant", k, end_of(k), std::to_string(v + 1) + suffix);
          if (v > 0) add("constant", k, end_of(k), std::to_string(v - 1) + suffix);
        }
      }
      if (s == "." && k + 1 < fn.body_end && t[k + 1].kind == GlslToken::identifier && after_operand(t, k))
        if (const std::string sw = swizzle_swap(t[k + 1].text); !sw.empty()) add("swizzle", k + 1, end_of(k + 1), sw);

      if (t[k].kind != GlslToken::identifier || !is(t, k + 1, "(")) continue;
      const size_t open = k + 1, close = closing(t, open);
      if (close >= fn.body_end) continue;
      const auto args = arguments(t, open, close);
      static const std::map<std::string, std::string> swapped_call = {{"min", "max"}, {"max", "min"}, {"floor", "ceil"}, {"ceil", "floor"}};
      if (const auto c = swapped_call.find(s); c != swapped_call.end()) add("call", k, end_of(k), c->second);
      const bool guard = (s == "normalize" && args.size() == 1) || (s == "clamp" && args.size() == 3) ||
                         ((s == "max" || s == "min") && args.size() == 2);
      if (guard) add("guard", k, end_of(close), "(" + text_of(args[0].first, args[0].second) + ")");
      // Not the arguments of a commutative built-in: swapping them is equivalent by definition.
      static const std::set<std::string> no_swap = {"if", "while", "for", "switch", "min", "max", "dot", "distance"};
      if (args.size() == 2 && !no_swap.count(s)) {
        const std::string a = text_of(args[0].first, args[0].second), b = text_of(args[1].first, args[1].second);
        if (a != b && !a.empty() && !b.empty())
          add("swap", open + 1, end_of(close - 1), b + ", " + a);
      }
      if (s == "if") {
        // `if (c) return e;` or `if (c) { return e; }`, not followed by `else`.
        size_t r = close + 1;
        const bool braced = is(t, r, "{");
        if (braced) ++r;
        if (!is(t, r, "return")) continue;
        size_t semi = r;
        while (semi < fn.body_end && t[semi].text != ";") ++semi;
        size_t last = semi;
        if (braced) {
          if (!is(t, semi + 1, "}")) continue;
          last = semi + 1;
        }
        if (is(t, last + 1, "else") || last >= fn.body_end) continue;
        add("return", k, end_of(last), "");
      }
    }
  }
  return out;
}

std::string apply_mutant(const std::string& text, const Mutant& m) {
  std::string out = text;
  out.replace(m.offset, m.length, m.after);
  return out;
}

CallGraph call_graph(const std::vector<GlslFunction>& functions) {
  CallGraph g;
  for (const auto& f : functions) g.calls[f.name];  // every defined function, even a leaf
  for (const auto& f : functions)
    for (const auto& c : f.calls)
      if (g.calls.count(c) && c != f.name) g.calls[f.name].insert(c);
  return g;
}

std::set<std::string> CallGraph::reachable(const std::set<std::string>& roots) const {
  std::set<std::string> seen;
  std::deque<std::string> todo;
  for (const auto& r : roots)
    if (calls.count(r) && seen.insert(r).second) todo.push_back(r);
  while (!todo.empty()) {
    const std::string f = todo.front();
    todo.pop_front();
    for (const auto& c : calls.at(f))
      if (seen.insert(c).second) todo.push_back(c);
  }
  return seen;
}

std::set<std::string> identifiers_of(const std::string& glsl) {
  std::set<std::string> out;
  for (const auto& t : glsl_tokens(glsl))
    if (t.kind == GlslToken::identifier) out.insert(t.text);
  return out;
}

}  // namespace sc
