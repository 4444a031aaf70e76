// The GLSL compiler: includes against a library root, defines, error messages that name the
// library file and line, and a SPIR-V cache that survives corruption and unwritable places.
#include <gtest/gtest.h>

#include <fstream>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

ShaderSource kernel_including(const std::string& file, const std::string& body = "") {
  return {"kernel test", "#version 460\n#include \"" + file + "\"\nlayout(local_size_x = 1) in;\n"
                         "layout(std430, binding = 0) buffer B { float x[]; };\n"
                         "void main() { " + body + " }\n",
          Stage::compute, {}};
}

// The 1-based line of the first occurrence of `needle` in a file of the scratch library.
int line_of(const fs::path& file, const std::string& needle) {
  std::ifstream in(file);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find(needle) != std::string::npos) return n;
  return -1;
}

struct TempDir {
  fs::path path;
  TempDir() {
    char t[] = "/tmp/shaderconf-cache-XXXXXX";
    path = mkdtemp(t);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

TEST(Compiler, CompilesAKernelThatIncludesTheLibrary) {
  TempDir cache;
  Compiler c({}, cache.path);
  const auto words = c.compile(kernel_including("common/brdf.glsl", "x[0] = D_GGX(x[1], x[2]);"));
  ASSERT_GT(words.size(), 5u);
  EXPECT_EQ(words[0], 0x07230203u);  // SPIR-V magic
  EXPECT_EQ(c.stats().compiles, 1u);
}

TEST(Compiler, ListsTransitiveIncludes) {
  const auto inc = compiler().includes_of("#include \"common/brdf.glsl\"\n");
  EXPECT_EQ(inc, (std::vector<std::string>{"common/brdf.glsl", "common/constants.glsl"}));
}

TEST(Compiler, AppliesDefines) {
  TempDir cache;
  Compiler c({}, cache.path);
  ShaderSource s = kernel_including("common/constants.glsl", "x[0] = VALUE;");
  s.defines = {{"VALUE", "2.0"}};
  EXPECT_NO_THROW(c.compile(s));
  s.defines.clear();
  EXPECT_THROW(c.compile(s), CompileError);
}

TEST(Compiler, ASyntaxErrorNamesTheLibraryFileAndLine) {
  ScratchLibrary lib;
  lib.write("common/broken.glsl", "#ifndef BROKEN_GLSL\n#define BROKEN_GLSL\nfloat f(float x) { return x +; }\n#endif\n");
  Compiler c(lib.root(), "off");
  try {
    c.compile(kernel_including("common/broken.glsl"));
    FAIL() << "no CompileError";
  } catch (const CompileError& e) {
    const std::string msg = e.what();
    // First line: "<root>/common/broken.glsl:3: '' : syntax error ..." - the library file,
    // not the generated kernel.
    const std::string first = msg.substr(0, msg.find('\n'));
    EXPECT_NE(first.find("common/broken.glsl:3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("syntax error"), std::string::npos) << msg;
    EXPECT_NE(msg.find("glslang said:"), std::string::npos) << msg;  // the whole log follows
  }
}

TEST(Compiler, AnErrorInsideARealLibraryFileNamesThatFileAndLine) {
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "float a2 = a * a;\n    float d", "float a2 = a * undeclared_thing;\n    float d");
  const int line = line_of(lib.root() / "common/brdf.glsl", "undeclared_thing");
  ASSERT_GT(line, 0);
  Compiler c(lib.root(), "off");
  try {
    c.compile(kernel_including("common/brdf.glsl"));
    FAIL() << "no CompileError";
  } catch (const CompileError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind((lib.root() / "common/brdf.glsl").string() + ":" + std::to_string(line) + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find("undeclared_thing"), std::string::npos) << msg;
  }
}

TEST(Compiler, AMissingIncludeIsNamed) {
  Compiler c({}, "off");
  try {
    c.compile(kernel_including("common/no_such_file.glsl"));
    FAIL() << "no CompileError";
  } catch (const CompileError& e) {
    EXPECT_NE(std::string(e.what()).find("common/no_such_file.glsl"), std::string::npos) << e.what();
  }
}

TEST(SpirvCache, SecondCompileIsACacheHit) {
  TempDir cache;
  const auto src = kernel_including("common/brdf.glsl", "x[0] = V_SmithGGX(x[1], x[2], x[3]);");
  Compiler a({}, cache.path);
  const auto w1 = a.compile(src);
  Compiler b({}, cache.path);  // another process would see the same files
  const auto w2 = b.compile(src);
  EXPECT_EQ(w1, w2);
  EXPECT_EQ(b.stats().cache_hits, 1u);
  EXPECT_EQ(b.stats().compiles, 0u);
}

TEST(SpirvCache, AChangeInAnIncludedFileMissesTheCache) {
  TempDir cache;
  ScratchLibrary lib;
  const auto src = kernel_including("common/brdf.glsl", "x[0] = D_GGX(x[1], x[2]);");
  Compiler a(lib.root(), cache.path);
  a.compile(src);
  lib.replace("common/constants.glsl", "0.0001", "0.001");
  Compiler b(lib.root(), cache.path);
  b.compile(src);
  EXPECT_EQ(b.stats().cache_hits, 0u);
  EXPECT_EQ(b.stats().compiles, 1u);
}

TEST(SpirvCache, CorruptEntriesAreIgnoredAndRewritten) {
  TempDir cache;
  const auto src = kernel_including("common/brdf.glsl", "x[0] = D_GGX(x[1], x[2]);");
  Compiler a({}, cache.path);
  const auto good = a.compile(src);
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(cache.path)) entries.push_back(e.path());
  ASSERT_EQ(entries.size(), 1u);
  const auto size = fs::file_size(entries[0]);
  // Truncated, then a flipped byte in the middle: each must be recompiled, never trusted.
  for (int damage = 0; damage < 2; ++damage) {
    if (damage == 0) {
      fs::resize_file(entries[0], size / 2);
    } else {
      std::fstream f(entries[0], std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(std::streamoff(size - 8));
      f.put('\x5a');
    }
    Compiler b({}, cache.path);
    EXPECT_EQ(b.compile(src), good);
    EXPECT_EQ(b.stats().compiles, 1u) << "damage " << damage;
    EXPECT_EQ(fs::file_size(entries[0]), size);  // rewritten whole
  }
}

TEST(SpirvCache, AnUnwritableCacheIsSkipped) {
  TempDir dir;
  const fs::path not_a_dir = dir.path / "file";
  std::ofstream(not_a_dir) << "x";
  Compiler c({}, not_a_dir / "cache");
  const auto src = kernel_including("common/constants.glsl", "x[0] = PI;");
  EXPECT_NO_THROW(c.compile(src));
  EXPECT_NO_THROW(c.compile(src));
  EXPECT_EQ(c.stats().compiles, 2u);
  EXPECT_GE(c.stats().cache_write_failures, 1u);
}

}  // namespace
}  // namespace sc::testing
