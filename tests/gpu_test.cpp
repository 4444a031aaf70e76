#include "tests/gpu_test.h"

#include <unistd.h>

#include <fstream>
#include <memory>
#include <sstream>

#include "harness/core/error.h"
#include "harness/vulkan/compute.h"

namespace sc::testing {

namespace fs = std::filesystem;

Context& gpu() { return Context::shared(); }

Compiler& compiler() {
  static Compiler c;
  return c;
}

FunctionResult run_function(const FunctionUnderTest& f, Compiler& with) {
  SuiteRunner runner(gpu(), with);
  return runner.run(f);
}

std::vector<float> evaluate(const FunctionUnderTest& f, const std::vector<float>& inputs,
                            Compiler& with) {
  SuiteRunner runner(gpu(), with);
  return runner.evaluate(f, inputs);
}

const FunctionUnderTest& function(const std::string& id) {
  const FunctionUnderTest* f = Registry::global().find(id);
  if (!f) throw Error("no function under test named " + id);
  return *f;
}

FunctionUnderTest placed(const FunctionUnderTest& f, const Compiler& in) {
  Placement p = place(f, in);
  if (p.kind != Placement::judged) throw Error(f.name() + ": " + p.why);
  return std::move(p.f);
}

void GpuTest::SetUp() {
  if (Context::shared_exists() && gpu().poisoned())
    FAIL() << "the device is still running a hung dispatch of an earlier test in this process";
}

void GpuTest::TearDown() {
  if (!Context::shared_exists()) return;
  for (const auto& m : gpu().take_validation_messages()) ADD_FAILURE() << "validation layer " << m;
}

namespace {

std::vector<std::pair<std::string, std::string>>& library_files() {
  static std::vector<std::pair<std::string, std::string>> files;
  return files;
}

class FunctionTest : public GpuTest {
 public:
  explicit FunctionTest(const FunctionUnderTest* f) : f_(f) {}
  void TestBody() override {
    const FunctionResult r = run_function(*f_);
    EXPECT_EQ(r.verdict, Verdict::pass) << r.report(*f_);
    EXPECT_EQ(r.judgement.stats.count() + r.judgement.unconstrained, r.judgement.values);
    // The dense-domain requirement: every function declares at least 2^20 input points, and a
    // run judges what the sample rule keeps of them (Domain::thinned; `--all-samples` judges
    // all). Scene functions (shadow maps, the fragment stage) are judged on the values of their
    // constructed scenes, whose coverage is their own; they must judge something.
    if (!f_->generated()) {
      EXPECT_GT(r.samples, 0u) << f_->name() << " judged nothing";
    } else {
      const Domain declared = f_->kernel().domain();
      EXPECT_GE(declared.size(), uint64_t(1) << 20) << f_->name() << " declares too few inputs";
      EXPECT_EQ(r.samples, declared.thinned(kRuleSamples).size()) << f_->name() << " is not judged by the sample rule";
    }
  }

 private:
  const FunctionUnderTest* f_;
};

}  // namespace

std::vector<void (*)()>& registrars() {
  static std::vector<void (*)()> list;
  return list;
}

bool add_test_registrar(void (*registrar)()) {
  registrars().push_back(registrar);
  return true;
}

bool add_library_file(const std::string& file, const std::string& suite) {
  library_files().emplace_back(file, suite);
  return true;
}

void register_library_file_tests() {
  for (auto r : registrars()) r();
  // A file with functions that no declaration is placed in registers nothing here:
  // LibraryStubs.EveryLibraryFileWithFunctionsHasADeclaration (tests/harness) names it.
  for (const auto& [file, suite] : library_files())
    for (const auto& f : Registry::global().functions()) {
      if (placed_file(f, compiler()) != file) continue;
      const FunctionUnderTest* fp = &f;
      ::testing::RegisterTest(suite.c_str(), f.name().c_str(), nullptr, nullptr, __FILE__,
                              __LINE__, [fp]() -> GpuTest* { return new FunctionTest(fp); });
    }
}

ScratchLibrary::ScratchLibrary() {
  char tmpl[] = "/tmp/shaderconf-library-XXXXXX";
  const char* dir = mkdtemp(tmpl);
  if (!dir) throw Error("mkdtemp failed");
  root_ = dir;
  fs::copy(compiler().library_root(), root_, fs::copy_options::recursive);
}

ScratchLibrary::~ScratchLibrary() {
  std::error_code ec;
  fs::remove_all(root_, ec);
}

void ScratchLibrary::replace(const std::string& file, const std::string& from, const std::string& to) {
  std::ifstream in(root_ / file);
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  const auto pos = text.find(from);
  if (pos == std::string::npos) {
    ADD_FAILURE() << "'" << from << "' not found in " << file;
    return;
  }
  text.replace(pos, from.size(), to);
  write(file, text);
}

void ScratchLibrary::write(const std::string& file, const std::string& text) {
  fs::create_directories((root_ / file).parent_path());
  std::ofstream(root_ / file, std::ios::trunc) << text;
}

}  // namespace sc::testing
