// The judges bite: each entry of tests/mutations.json is a small wrong change to the library
// (a constant off in its fourth digit, a guard removed, a swapped argument, a wrong exponent,
// a rewrite the reference did not follow). Applied to a scratch copy of glsl/, it must be
// rejected by the judge the entry names; the test says which judges rejected it.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/gpu_test.h"

#ifndef SHADERCONF_SOURCE_DIR
#error "SHADERCONF_SOURCE_DIR must point at the checkout"
#endif

namespace sc::testing {
namespace {

struct Mutation {
  std::string name, function, file, from, to, caught_by;
};

class MutationTest : public GpuTest {
 public:
  explicit MutationTest(Mutation m) : m_(std::move(m)) {}
  void TestBody() override {
    ScratchLibrary lib;
    lib.replace(m_.file, m_.from, m_.to);
    if (HasFailure()) return;
    Compiler mutated(lib.root());
    const FunctionUnderTest& f = function(m_.function);
    const FunctionResult r = run_function(f, mutated);
    ASSERT_NE(r.verdict, Verdict::error) << r.error;
    const bool spec = r.spec_verdict == Verdict::fail, strict = r.strict_verdict == Verdict::fail;
    const std::string summary = "rejected by: " + std::string(spec ? "spec judge " : "") +
                                (strict ? "strict judge" : "") + (spec || strict ? "" : "nothing");
    std::printf("%s: %s (%llu spec, %llu strict failures)\n", m_.name.c_str(), summary.c_str(),
                (unsigned long long)r.judgement.failed, (unsigned long long)r.strict.failed);
    const bool strict_available = r.strict_verdict != Verdict::skipped;
    if (m_.caught_by == "spec") {
      EXPECT_TRUE(spec) << m_.name << " must be rejected by the spec judge; " << summary << "\n" << r.report(f);
    } else {
      if (!strict_available) GTEST_SKIP() << "strict judge unavailable: " << r.strict_note;
      EXPECT_TRUE(strict) << m_.name << " must be rejected by the strict judge; " << summary << "\n" << r.report(f);
      if (m_.caught_by == "strict_only") {
        EXPECT_FALSE(spec) << m_.name << " is a rewrite the Vulkan rules allow; the spec judge must accept it\n"
                           << r.report(f);
      }
    }
  }

 private:
  Mutation m_;
};

void register_mutations() {
  std::ifstream in(std::string(SHADERCONF_SOURCE_DIR) + "/tests/mutations.json");
  const auto doc = nlohmann::json::parse(in);
  for (const auto& e : doc.at("mutations")) {
    Mutation m{e.at("name"), e.at("function"), e.at("file"), e.at("from"), e.at("to"), e.at("caught_by")};
    ::testing::RegisterTest("Mutations", m.name.c_str(), nullptr, nullptr, __FILE__, __LINE__,
                            [m]() -> GpuTest* { return new MutationTest(m); });
  }
}

const bool registered [[maybe_unused]] = add_test_registrar(&register_mutations);

}  // namespace
}  // namespace sc::testing
