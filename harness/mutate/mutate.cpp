#include "harness/mutate/mutate.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>

namespace sc {

namespace {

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
      const size_t open = k + 1, close = closing_bracket(t, open);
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

}  // namespace sc
