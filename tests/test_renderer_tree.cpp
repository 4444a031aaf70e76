// A library tree laid out the way a renderer keeps its shaders, not the way this repository
// does (issue 14), judged by `shaderconf run --library-root` as a new user would:
//   - shaders/ as the root, with stage files beside the library files (forward.frag,
//     rt/raygen.rgen) that nothing includes;
//   - both include forms: common/brdf.glsl includes "common/constants.glsl" (from the root),
//     common/shadow.glsl includes "noise.glsl" (relative to itself);
//   - a function living in another file than this repository's: rotate_y in
//     common/math_utils.glsl (there is no common/transform.glsl);
//   - no Fd_Lambert (the renderer writes the diffuse term inline);
//   - a function the suite does not know: common/probe_grid.glsl's probe_weight;
//   - bindings.glsl as the renderer has it: the bindless arrays unsized, indexed through
//     nonuniformEXT, with no knob to size them (lavapipe 22.3 has no runtimeDescriptorArray),
//     and its padding members named otherwise (pad0, reserved) than the C++ side's _padding0
//     (issue 26: the contract rows compare by offset and type, not by the names of padding);
//   - shadow.glsl without this repository's HIMALAYA_STAGE_FREE guard: the fragment-only
//     functions (prepare_shadow_proj's dFdx, sample_shadow_pcss's gl_FragCoord) beside the
//     PCF ones, so a compute kernel that included the file whole would not compile (issue 26).
// The tree is made from this checkout's glsl/ with those edits, so that every other function
// is the library the suite is built around and must pass.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <string>

#include "harness/compile/compiler.h"
#include "harness/compile/glsl_source.h"
#include "harness/registry/declare.h"
#include "harness/run/suite_runner.h"
#include "tests/gpu_test.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("fixture: '" + from + "' not found");
  return text.replace(at, from.size(), to);
}

// The renderer-like tree under dir/shaders.
fs::path renderer_tree(const fs::path& dir) {
  const fs::path glsl = fs::path(SHADERCONF_SOURCE_DIR) / "glsl", root = dir / "shaders";
  fs::copy(glsl, root, fs::copy_options::recursive);
  // Relative include, resolved against the including file's directory first.
  write(root / "common/shadow.glsl",
        replaced(read_text(root / "common/shadow.glsl"), "#include \"common/noise.glsl\"", "#include \"noise.glsl\""));
  // No Fd_Lambert: its definition cut out of brdf.glsl.
  std::string brdf = read_text(root / "common/brdf.glsl");
  const size_t begin = brdf.find("vec3 Fd_Lambert(");
  const size_t end = brdf.find("\n}\n", begin);
  if (begin == std::string::npos || end == std::string::npos) throw std::runtime_error("fixture: no Fd_Lambert to cut");
  write(root / "common/brdf.glsl", brdf.erase(begin, end + 3 - begin));
  // The renderer's bindless arrays: unsized, GL_EXT_nonuniform_qualifier, no fixed-size branch.
  std::string bindings = read_text(root / "common/bindings.glsl");
  const size_t knob = bindings.find("#ifdef HIMALAYA_BINDLESS_CAPACITY");
  const size_t knob_end = bindings.find("#endif", knob);
  if (knob == std::string::npos || knob_end == std::string::npos) throw std::runtime_error("fixture: no bindless knob");
  bindings.replace(knob, knob_end + 6 - knob,
                   "#extension GL_EXT_nonuniform_qualifier : require\n"
                   "layout(set = 1, binding = 0) uniform sampler2D textures[];\n"
                   "layout(set = 1, binding = 1) uniform samplerCube cubemaps[];");
  // The renderer's names for the padding members.
  bindings = replaced(bindings, "    uint  _padding;                      // 76", "    uint  reserved;                      // 76");
  for (const char* n : {"0", "1", "2"}) bindings = replaced(bindings, std::string("uint _padding") + n + ";", std::string("uint pad") + n + ";");
  write(root / "common/bindings.glsl", bindings);
  // No HIMALAYA_STAGE_FREE guard: the derivative and gl_FragCoord users stand beside the PCF
  // functions, as in the renderer's file.
  write(root / "common/shadow.glsl", replaced(replaced(read_text(root / "common/shadow.glsl"), "#ifndef HIMALAYA_STAGE_FREE\n", "\n"),
                                              "#endif // HIMALAYA_STAGE_FREE\n", "\n"));
  // rotate_y lives in another file.
  fs::rename(root / "common/transform.glsl", root / "common/math_utils.glsl");
  // A file the suite knows nothing of, and stage files.
  write(root / "common/probe_grid.glsl",
        "#ifndef PROBE_GRID_GLSL\n#define PROBE_GRID_GLSL\n"
        "float probe_weight(vec3 p, vec3 probe) {\n    vec3 d = abs(p - probe);\n"
        "    return max(0.0, 1.0 - max(d.x, max(d.y, d.z)));\n}\n#endif\n");
  write(root / "forward.frag",
        "#version 460\n#include \"common/brdf.glsl\"\nlayout(location = 0) out vec4 color;\n"
        "void main() { color = vec4(D_GGX(0.5, 0.5)); }\n");
  write(root / "rt/raygen.rgen", "#version 460\n#extension GL_EXT_ray_tracing : require\nvoid main() {}\n");
  return root;
}

std::map<std::string, json> by_id(const json& results) {
  std::map<std::string, json> m;
  for (const auto& f : results["functions"]) m[f["id"].get<std::string>()] = f;
  return m;
}

// `list` names the file each declaration is placed in on the tree it is given, not this
// repository's: rotate_y where the tree moved it, D_GGX where both have it, and Fd_Lambert,
// which the tree lacks, with no file and why. A file pattern still selects the missing one.
TEST(RendererTree, ListShowsTheFileOfEachDeclarationInTheTree) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  const ToolRun r = run_command("SHADERCONF_LIBRARY_ROOT=" + root.string() + " " + tool_path().string() +
                                " list --filter 'rotate_y,common/brdf.glsl'");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"((^|\n)rotate_y +common/math_utils\.glsl )"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"((^|\n)D_GGX +common/brdf\.glsl )"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"((^|\n)Fd_Lambert +- +missing: Fd_Lambert is defined by no file)")))
      << r.output;
}

TEST(RendererTree, FunctionsAreJudgedWhereTheyLiveAndAbsentOnesAreMissing) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  const fs::path out = dir.path() / "results.json";
  const ToolRun r = run_tool("run --library-root " + root.string() + " --output " + out.string() +
                             " --filter 'common/*' --max-samples 4096 --history off");
  // Every function passes or is missing: nothing fails and nothing is an error.
  EXPECT_EQ(r.rc, 0) << r.output;
  const json results = json::parse(read_text(out));
  const auto fns = by_id(results);
  ASSERT_TRUE(fns.count("Fd_Lambert")) << r.output;
  EXPECT_EQ(fns.at("Fd_Lambert")["verdict"], "missing") << r.output;
  EXPECT_NE(fns.at("Fd_Lambert")["error"].get<std::string>().find("defined by no file of the library"), std::string::npos);
  EXPECT_NE(r.output.find("MISSING Fd_Lambert"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 missing from the library"), std::string::npos) << r.output;
  EXPECT_EQ(results["summary"]["missing"], 1);
  // rotate_y is judged in the file that has it.
  ASSERT_TRUE(fns.count("rotate_y"));
  EXPECT_EQ(fns.at("rotate_y")["verdict"], "pass") << r.output;
  EXPECT_EQ(fns.at("rotate_y")["file"], "common/math_utils.glsl");
  // The relative include of shadow.glsl resolved: its functions ran and passed.
  // Every shadow scene runs although the file holds fragment-only functions beside the PCF
  // ones, and the contract rows judge the tree whose padding is named otherwise.
  for (const char* id : {"select_cascade_1_cascade", "shadow_distance_fade", "sample_shadow_pcf", "blocker_search",
                         "prepare_shadow_proj", "sample_shadow_pcss", "blend_cascade_shadow", "D_GGX",
                         "interleaved_gradient_noise", "contract_layout", "contract_round_trip"}) {
    ASSERT_TRUE(fns.count(id)) << id << "\n" << r.output;
    EXPECT_EQ(fns.at(id)["verdict"], "pass") << id << "\n" << r.output;
  }
  for (const auto& [id, f] : fns)
    EXPECT_TRUE(f["verdict"] == "pass" || f["verdict"] == "missing") << id << ": " << f["verdict"] << " " << f.value("error", "");
  // The function the suite does not know is judged from its own code (issue 27), where the
  // tree defines it, and so is not untested.
  ASSERT_TRUE(fns.count("probe_weight")) << r.output;
  EXPECT_EQ(fns.at("probe_weight")["judged_by"], "code") << r.output;
  EXPECT_EQ(fns.at("probe_weight")["file"], "common/probe_grid.glsl");
  for (const auto& u : results["coverage"]["untested"]) EXPECT_NE(u["function"], "probe_weight") << results["coverage"].dump(1);
  EXPECT_NE(r.output.find("probe_weight"), std::string::npos) << r.output;

  // The JUnit report skips the missing function with the reason.
  const fs::path junit = dir.path() / "junit.xml";
  const ToolRun j = run_tool("run --library-root " + root.string() + " --junit " + junit.string() +
                             " --filter Fd_Lambert --history off");
  EXPECT_EQ(j.rc, 0) << j.output;
  const std::string xml = read_text(junit);
  EXPECT_NE(xml.find("<skipped message=\"missing: Fd_Lambert is defined by no file"), std::string::npos) << xml;
}

TEST(RendererTree, CoverageListsWhatNoDeclarationCovers) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  const ToolRun r = run_tool("coverage --library-root " + root.string());
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("untested  probe_weight"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("common/probe_grid.glsl:3"), std::string::npos) << r.output;
  // A function under test is not listed; neither are stage files' main functions.
  EXPECT_EQ(r.output.find("untested  D_GGX "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("untested  main "), std::string::npos) << r.output;
}

// A function defined in two files of the tree: which one is under test is ambiguous, and the
// error names both instead of judging whichever a kernel happens to include.
TEST(RendererTree, AFunctionDefinedInTwoFilesIsAnErrorNamingBoth) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  write(root / "common/legacy.glsl", "vec3 rotate_y(vec3 d, float s, float c) { return d; }\n");
  const fs::path out = dir.path() / "results.json";
  const ToolRun r = run_tool("run --library-root " + root.string() + " --output " + out.string() +
                             " --filter rotate_y --history off");
  EXPECT_EQ(r.rc, 1) << r.output;
  const auto fns = by_id(json::parse(read_text(out)));
  EXPECT_EQ(fns.at("rotate_y")["verdict"], "error");
  const std::string e = fns.at("rotate_y")["error"];
  EXPECT_NE(e.find("common/legacy.glsl:1"), std::string::npos) << e;
  EXPECT_NE(e.find("common/math_utils.glsl:11"), std::string::npos) << e;
}

// gate --untested: the baseline records the library's untested functions; a change that adds
// one more without a test fails the gate, naming it, and one that adds none passes. Without
// derivation (--derived-samples 0): with it, the new function is judged from its code.
TEST(RendererTree, GateUntestedFailsOnAFunctionAddedWithoutATest) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  const std::string lib = " --library-root " + root.string() +
                          " --filter 'common/brdf.glsl' --max-samples 4096 --history off --derived-samples 0";
  const fs::path r1 = dir.path() / "r1.json", r2 = dir.path() / "r2.json", base = dir.path() / "base.json";
  ASSERT_EQ(run_tool("run" + lib + " --output " + r1.string()).rc, 0);
  const ToolRun b = run_tool("baseline update " + r1.string() + " --baseline " + base.string());
  ASSERT_EQ(b.rc, 0) << b.output;  // Fd_Lambert missing is recorded, not refused as a failure
  EXPECT_EQ(json::parse(read_text(base))["functions"]["Fd_Lambert"]["verdict"], "missing");
  const ToolRun same = run_tool("gate " + r1.string() + " --baseline " + base.string() + " --untested");
  EXPECT_EQ(same.rc, 0) << same.output;

  write(root / "common/irradiance.glsl", "float sh_irradiance(float x) {\n    return x * 0.886227;\n}\n");
  ASSERT_EQ(run_tool("run" + lib + " --output " + r2.string()).rc, 0);
  const ToolRun added = run_tool("gate " + r2.string() + " --baseline " + base.string() + " --untested");
  EXPECT_EQ(added.rc, 1) << added.output;
  EXPECT_NE(added.output.find("sh_irradiance"), std::string::npos) << added.output;
  EXPECT_NE(added.output.find("common/irradiance.glsl:1"), std::string::npos) << added.output;
  EXPECT_EQ(run_tool("gate " + r2.string() + " --baseline " + base.string()).rc, 0) << "without --untested";
  // With derivation the new function has a test the day it is written: its code's sets.
  const fs::path r3 = dir.path() / "r3.json";
  const ToolRun derived = run_tool("run --library-root " + root.string() +
                                   " --filter 'sh_irradiance' --history off --output " + r3.string());
  ASSERT_EQ(derived.rc, 0) << derived.output;
  const json d3 = json::parse(read_text(r3));
  ASSERT_EQ(d3["functions"].size(), 1u) << derived.output;
  EXPECT_EQ(d3["functions"][0]["judged_by"], "code");
  EXPECT_EQ(d3["functions"][0]["file"], "common/irradiance.glsl");
  for (const auto& u : d3["coverage"]["untested"]) EXPECT_NE(u["function"], "sh_irradiance") << d3["coverage"].dump();
}

// The library's shaderconf.json holds what cannot be inferred: a file that needs a define and
// a prerequisite include before it, a function placed in one of two files that define it, a
// function left out with the reason; and it is strict.
TEST(RendererTree, TheLibraryConfigurationFileIsApplied) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  // math_utils.glsl now needs RENDERER_MATH and constants.glsl (PI) before it.
  write(root / "common/math_utils.glsl", "#ifndef RENDERER_MATH\n#error \"math_utils.glsl needs RENDERER_MATH\"\n#endif\n"
                                          "const float kRendererTwoPi = 2.0 * PI;\n" +
                                              read_text(root / "common/math_utils.glsl"));
  write(root / "common/legacy.glsl", "vec3 rotate_y(vec3 d, float s, float c) { return d; }\n");
  const fs::path out = dir.path() / "results.json";
  const std::string args = "run --library-root " + root.string() + " --output " + out.string() +
                           " --filter 'rotate_y,Fd_Lambert' --history off";
  const ToolRun before = run_tool(args);
  EXPECT_EQ(before.rc, 1) << before.output;  // rotate_y is ambiguous: an error
  write(root / "shaderconf.json", R"({
    "format": "shaderconf-library", "version": 1,
    "files": {"common/math_utils.glsl": {"defines": {"RENDERER_MATH": "1"}, "includes": ["common/constants.glsl"]}},
    "functions": {"rotate_y": {"file": "common/math_utils.glsl"}},
    "exclude": {"Fd_Lambert": "the diffuse term is written inline in forward.frag"}
  })");
  const ToolRun after = run_tool(args);
  EXPECT_EQ(after.rc, 0) << after.output;
  const auto fns = by_id(json::parse(read_text(out)));
  EXPECT_EQ(fns.at("rotate_y")["verdict"], "pass") << after.output;
  EXPECT_EQ(fns.at("rotate_y")["file"], "common/math_utils.glsl");
  EXPECT_EQ(fns.at("Fd_Lambert")["verdict"], "missing");
  EXPECT_NE(fns.at("Fd_Lambert")["error"].get<std::string>().find("excluded by " + (root / "shaderconf.json").string() +
                                                                  ": the diffuse term is written inline"),
            std::string::npos)
      << fns.at("Fd_Lambert")["error"];
  // A typo is an error naming its path, before anything runs.
  write(root / "shaderconf.json", R"({"format": "shaderconf-library", "version": 1, "exclude": {}, "fiels": {}})");
  const ToolRun typo = run_tool(args);
  EXPECT_EQ(typo.rc, 2) << typo.output;
  EXPECT_NE(typo.output.find("shaderconf.json: fiels: unknown key"), std::string::npos) << typo.output;
  EXPECT_EQ(typo.output.find("shaderconf run:"), std::string::npos) << typo.output;
}

// The renderer keeps all the path-tracing maths in rt/pt_common.glsl, a file written for
// ray-tracing stages: it enables GL_EXT_ray_tracing, needs HIMALAYA_RT and bindings.glsl
// before it (given in shaderconf.json), and holds a payload and a function that calls
// traceRayEXT, neither of which a compute shader may have. Each sampling function is judged
// in a compute kernel built from it and what it calls, on lavapipe.
TEST(RendererTree, ThePathTracingMathsInsideARayTracingOnlyFileAreJudgedInCompute) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  const std::string sampling = read_text(root / "rt/pt_sampling.glsl");
  fs::remove(root / "rt/pt_sampling.glsl");
  write(root / "rt/pt_common.glsl",
        "#extension GL_EXT_ray_tracing : require\n" +
            replaced(read_text(root / "rt/pt_common.glsl"), "#include \"rt/pt_sampling.glsl\"", sampling) +
            "layout(location = 0) rayPayloadEXT vec4 pt_payload;\n"
            "layout(std430, set = 3, binding = 0) readonly buffer PtPassData { vec4 pt_pass[]; };\n"
            "void pt_trace_shadow(vec3 origin, vec3 direction) {\n"
            "    traceRayEXT(tlas, gl_RayFlagsTerminateOnFirstHitEXT, 0xffu, 0u, 0u, 0u, origin, 0.001, direction, 100.0, 0);\n"
            "}\n");
  write(root / "shaderconf.json", R"({"format": "shaderconf-library", "version": 1,
    "files": {"rt/pt_common.glsl": {"defines": {"HIMALAYA_RT": ""}, "includes": ["common/bindings.glsl"]}}})");
  // rand_pt and interpolate_hit run their own scene kernels, which include the file the
  // function lives in (here pt_common.glsl, with rand_pt reading the unsized textures[]).
  const std::string fns_filter = "pcg_hash,sobol_sample,sample_cosine_hemisphere,pdf_cosine_hemisphere,sample_ggx_vndf,"
                                 "pdf_ggx_vndf,russian_roulette,mis_power_heuristic,rand_pt,interpolate_hit";
  const fs::path out = dir.path() / "results.json";
  const ToolRun r = run_tool("run --library-root " + root.string() + " --output " + out.string() + " --filter '" +
                             fns_filter + "' --max-samples 65536 --history off");
  EXPECT_EQ(r.rc, 0) << r.output;
  const auto fns = by_id(json::parse(read_text(out)));
  EXPECT_EQ(fns.size(), 10u) << r.output;
  for (const auto& [id, f] : fns) {
    EXPECT_EQ(f["verdict"], "pass") << id << ": " << f.value("error", "") << "\n" << r.output;
    EXPECT_EQ(f["file"], "rt/pt_common.glsl") << id;
  }
}

// What the kernel of one function keeps of a ray-tracing file: its own definition and the
// functions it calls; the others blanked with their lines kept (messages name the right
// line), preprocessor lines untouched, stage-only globals and unused acceleration structures
// removed.
TEST(KeepOnlyFunctions, BlanksWhatTheFunctionDoesNotUse) {
  const std::string text =
      "#extension GL_EXT_ray_tracing : require\n"
      "layout(set = 0, binding = 4) uniform accelerationStructureEXT tlas;\n"
      "layout(location = 0) rayPayloadEXT vec4 payload;\n"
      "float helper(float x) { return x * 2.0; }\n"
      "#ifdef A\n"
      "void trace() { traceRayEXT(tlas, 0u, 0xffu, 0u, 0u, 0u, vec3(0), 0.0, vec3(1), 1.0, 0); }\n"
      "#endif\n"
      "float f(float x) { return helper(x) + 1.0; }\n";
  const std::string kept = keep_only_functions(text, {"f", "helper"});
  EXPECT_EQ(std::count(kept.begin(), kept.end(), '\n'), std::count(text.begin(), text.end(), '\n'));
  EXPECT_EQ(kept.find("traceRayEXT"), std::string::npos) << kept;
  EXPECT_EQ(kept.find("rayPayloadEXT"), std::string::npos) << kept;
  EXPECT_EQ(kept.find("accelerationStructureEXT"), std::string::npos) << kept;
  EXPECT_NE(kept.find("#ifdef A\n"), std::string::npos) << kept;
  EXPECT_NE(kept.find("#endif\n"), std::string::npos) << kept;
  EXPECT_NE(kept.find("float helper(float x) { return x * 2.0; }"), std::string::npos) << kept;
  EXPECT_NE(kept.find("float f(float x) { return helper(x) + 1.0; }"), std::string::npos) << kept;
  // A kept function that names the acceleration structure keeps its declaration.
  EXPECT_NE(keep_only_functions(text, {"trace"}).find("accelerationStructureEXT tlas;"), std::string::npos);
}

// The CPU-GPU contract judged on the given tree, as rows of the run: on this library's
// bindings.glsl with the renderer's names for the padding (pad0, reserved: matched by offset
// and type) both pass; at the renderer's head GlobalUBO has grown to 960 bytes (two vec4s of
// the probe grid after inv_view) while the C++ side is 928, and the layout row fails naming
// both fields and both sizes. The round trip of the fields both sides have still passes. A
// padding member of another type is a finding naming both sides' names, not a compile error.
TEST(RendererTree, TheContractRowsJudgeTheGivenTreesDeclarations) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  const fs::path out = dir.path() / "results.json";
  const std::string args = "run --library-root " + root.string() + " --output " + out.string() +
                           " --filter 'contract_*' --history off";
  const ToolRun same = run_tool(args);
  EXPECT_EQ(same.rc, 0) << same.output;
  auto fns = by_id(json::parse(read_text(out)));
  ASSERT_EQ(fns.size(), 2u) << same.output;
  EXPECT_EQ(fns.at("contract_layout")["verdict"], "pass") << same.output;
  EXPECT_EQ(fns.at("contract_round_trip")["verdict"], "pass") << same.output;
  EXPECT_EQ(fns.at("contract_layout")["file"], "common/bindings.glsl");

  write(root / "common/bindings.glsl",
        replaced(read_text(root / "common/bindings.glsl"), "    mat4  inv_view;                      // 864\n} global;",
                 "    mat4  inv_view;                      // 864\n"
                 "    vec4  probe_grid_origin;             // 928\n"
                 "    vec4  probe_grid_extent;             // 944\n} global;"));
  const ToolRun grown = run_tool(args);
  EXPECT_EQ(grown.rc, 1) << grown.output;
  fns = by_id(json::parse(read_text(out)));
  EXPECT_EQ(fns.at("contract_layout")["verdict"], "fail") << grown.output;
  const auto findings = fns.at("contract_layout")["findings"];
  EXPECT_EQ(findings, json::array({"GlobalUBO.probe_grid_origin: the GLSL member at offset 928 has no C++ field",
                                   "GlobalUBO.probe_grid_extent: the GLSL member at offset 944 has no C++ field",
                                   "GlobalUBO: GLSL 960 bytes, C++ sizeof 928"}))
      << findings.dump(1);
  EXPECT_EQ(fns.at("contract_layout")["failed"], 3);
  EXPECT_NE(grown.output.find("GlobalUBO: GLSL 960 bytes, C++ sizeof 928"), std::string::npos) << grown.output;
  EXPECT_EQ(fns.at("contract_round_trip")["verdict"], "pass") << grown.output;

  write(root / "common/bindings.glsl", replaced(read_text(root / "common/bindings.glsl"), "uint pad1;", "float pad1;"));
  const ToolRun retyped = run_tool(args);
  EXPECT_EQ(retyped.rc, 1) << retyped.output;
  fns = by_id(json::parse(read_text(out)));
  EXPECT_EQ(fns.at("contract_layout")["verdict"], "fail") << retyped.output;
  const auto more = fns.at("contract_layout")["findings"];
  EXPECT_EQ(more.size(), 4u) << more.dump(1);
  EXPECT_NE(std::find(more.begin(), more.end(), "GPUInstanceData._padding1 (GLSL pad1): GLSL type float, the C++ side expects uint"),
            more.end())
      << more.dump(1);
  // The round trip reads the fields whose types agree (pad1 is the layout row's finding).
  EXPECT_EQ(fns.at("contract_round_trip")["verdict"], "pass") << retyped.output;
}

// A function that calls a stage-only built-in (here dFdx, as a renderer's filter-width helper
// does) cannot run in a compute kernel: it is `skipped` with what it uses, which is no failure
// of the run and no error, while the rest of its file is judged.
TEST(RendererTree, AFunctionUsingAStageOnlyBuiltInIsSkippedWithTheReason) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  write(root / "common/brdf.glsl", replaced(read_text(root / "common/brdf.glsl"), "float D_GGX(float NdotH, float roughness) {",
                                            "float D_GGX(float NdotH, float roughness) {\n"
                                            "    roughness = max(roughness, fwidth(NdotH));"));
  const fs::path out = dir.path() / "results.json";
  const ToolRun r = run_tool("run --library-root " + root.string() + " --output " + out.string() +
                             " --filter 'common/brdf.glsl' --max-samples 4096 --history off");
  EXPECT_EQ(r.rc, 0) << r.output;
  const json results = json::parse(read_text(out));
  const auto fns = by_id(results);
  EXPECT_EQ(fns.at("D_GGX")["verdict"], "skipped") << r.output;
  EXPECT_NE(fns.at("D_GGX")["error"].get<std::string>().find("D_GGX uses fwidth (fragment)"), std::string::npos)
      << fns.at("D_GGX")["error"];
  EXPECT_NE(r.output.find("SKIPPED D_GGX: D_GGX uses fwidth (fragment)"), std::string::npos) << r.output;
  EXPECT_EQ(results["summary"]["skipped"], 1);
  EXPECT_EQ(fns.at("V_SmithGGX")["verdict"], "pass") << r.output;
}

// What a kernel keeps of a library file: resources no kept code names go (an unused unsized
// texture array would need a capability lavapipe lacks); a block is kept when its instance or
// an anonymous block's member is named, and a macro's names count as used.
TEST(KeepOnlyFunctions, ResourceDeclarationsGoUnlessNamed) {
  const std::string text =
      "layout(set = 1, binding = 0) uniform sampler2D textures[];\n"
      "layout(std140, set = 0, binding = 0) uniform GlobalUBO { mat4 view; float exposure; } global;\n"
      "layout(std430, set = 0, binding = 1) readonly buffer Lights { vec4 lights[]; };\n"
      "layout(std430, set = 0, binding = 2) readonly buffer Unused { vec4 unused_data[]; };\n"
      "const float kScale = 2.0;\n"
      "float f(float x) { return x * global.exposure * kScale; }\n"
      "float g(float x) { return x + lights[0].x; }\n";
  const std::string only_f = keep_only_functions(text, {"f"});
  EXPECT_EQ(only_f.find("textures"), std::string::npos) << only_f;
  EXPECT_NE(only_f.find("} global;"), std::string::npos) << only_f;
  EXPECT_EQ(only_f.find("Lights"), std::string::npos) << only_f;
  EXPECT_EQ(only_f.find("Unused"), std::string::npos) << only_f;
  EXPECT_NE(only_f.find("const float kScale = 2.0;"), std::string::npos) << only_f;  // not a resource
  const std::string only_g = keep_only_functions(text, {"g"});
  EXPECT_NE(only_g.find("buffer Lights { vec4 lights[]; };"), std::string::npos) << only_g;  // a member named
  EXPECT_EQ(only_g.find("GlobalUBO"), std::string::npos) << only_g;
  EXPECT_TRUE(preprocessor_identifiers("#define LIGHT(i) lights[i]\nfloat h;\n").count("lights"));
}

// The bindless arrays made creatable: an unsized opaque array gets kBindlessElements elements
// (several, so that a scene can bind distinct images and a wrong index reads another one) and
// nonuniformEXT becomes the identity; a sized array, a storage buffer's runtime array and the
// lines stay as they are.
TEST(FixedDescriptorArrays, UnsizedOpaqueArraysGetSeveralElements) {
  const std::string text =
      "layout(set = 1, binding = 0) uniform sampler2D textures[];\n"
      "layout(set = 1, binding = 1) uniform samplerCube cubemaps[ ];\n"
      "layout(set = 1, binding = 2) uniform sampler2D fixed_size[4];\n"
      "layout(std430, set = 0, binding = 1) readonly buffer B { vec4 data[]; };\n"
      "vec4 f(uint i) { return texture(textures[nonuniformEXT(i)], vec2(0)) + data[i]; }\n";
  const std::string fixed = fixed_descriptor_arrays(text);
  EXPECT_GE(kBindlessElements, 4u);  // rand_pt's scene: index 1, index * 2 = 2 another bound image
  const std::string n = std::to_string(kBindlessElements);
  EXPECT_NE(fixed.find("uniform sampler2D textures[" + n + "];"), std::string::npos) << fixed;
  EXPECT_NE(fixed.find("uniform samplerCube cubemaps[ " + n + "];"), std::string::npos) << fixed;
  EXPECT_NE(fixed.find("fixed_size[4];"), std::string::npos) << fixed;
  EXPECT_NE(fixed.find("vec4 data[]; };"), std::string::npos) << fixed;
  EXPECT_EQ(fixed.find("nonuniformEXT"), std::string::npos) << fixed;
  EXPECT_NE(fixed.find("textures[             (i)]"), std::string::npos) << fixed;
  EXPECT_EQ(std::count(fixed.begin(), fixed.end(), '\n'), std::count(text.begin(), text.end(), '\n'));
}

// The harness's own input and output buffers take the lowest bindings of set 3 the library
// leaves free: a renderer's pass data at set 3, bindings 0 and 1, read by the function under
// test, stays where the library put it and is bound there.
TEST(HarnessBindings, TheKernelsBuffersAvoidTheLibrarysBindings) {
  EXPECT_EQ(free_harness_bindings({}).in, 0u);
  EXPECT_EQ(free_harness_bindings({}).out, 1u);
  const HarnessBindings b = free_harness_bindings({{3, 0}, {3, 1}, {3, 3}, {0, 2}});
  EXPECT_EQ(b.set, 3u);
  EXPECT_EQ(b.in, 2u);
  EXPECT_EQ(b.out, 4u);
  EXPECT_EQ(declared_bindings("layout(set = 3, binding = 0) buffer A { float a[]; };\n"
                              "layout(binding = 2, std140) uniform B { float b; };\n"),
            (std::set<std::pair<uint32_t, uint32_t>>{{3, 0}, {0, 2}}));

  TempDir dir;
  const fs::path root = dir.path() / "shaders";
  write(root / "pass/settings.glsl",
        "layout(std430, set = 3, binding = 0) readonly buffer PassScale { float pass_scale[]; };\n"
        "layout(std430, set = 3, binding = 1) readonly buffer PassBias { float pass_bias[]; };\n"
        "float scaled(float x) { return x * pass_scale[0] + pass_bias[0]; }\n");
  auto bytes_of = [](float v) {
    std::vector<std::byte> b(sizeof v);
    std::memcpy(b.data(), &v, sizeof v);
    return b;
  };
  // x * 2 + 0.5 is exact for these x: one right value.
  const FunctionUnderTest f = declare<float(float)>(
      {"x"}, exactly([](const float* in, float* out) { out[0] = in[0] * 2.0f + 0.5f; }),
      {.function = "scaled",
       .domain = [] { return Domain(std::vector<Factor>{scalar_factor(uniform_axis(0.0f, 1023.0f, 1024))}); },
       .bound = [=] {
         return std::vector<BoundData>{{3, 0, false, bytes_of(2.0f)}, {3, 1, false, bytes_of(0.5f)}};
       }});
  Compiler c(root, "off");
  const HarnessBindings io = harness_bindings(place(f, c).f, c);
  EXPECT_EQ(io.in, 2u);
  EXPECT_EQ(io.out, 3u);
  SuiteRunner runner(gpu(), c);
  const FunctionResult r = runner.run(f);
  EXPECT_EQ(r.verdict, Verdict::pass) << r.report(f);
  EXPECT_EQ(r.samples, 1024u);
}

}  // namespace
}  // namespace sc::testing

namespace sc::testing {
namespace {

// Issue 27, done when: a renderer's tree whose maths differ from this repository's ports in
// three functions (a sampling mapping mirrored, a distance fade of the other sense, a new
// function with no port) is judged whole. The two that differ fail as the code and its port
// computing different maths, with the GPU inside the code's own sets (not a driver failure);
// the new one is judged from its code; nothing is left untested or an error.
TEST(RendererTree, ItsOwnMathsAreFindingsAgainstThePortsNotDriverFailures) {
  TempDir dir;
  const fs::path root = renderer_tree(dir.path());
  write(root / "rt/pt_sampling.glsl", replaced(read_text(root / "rt/pt_sampling.glsl"),
                                               "float phi = PT_PI_BELOW * (2.0 * xi.y - 1.0);",
                                               "float phi = PT_PI_BELOW * (1.0 - 2.0 * xi.y);"));
  write(root / "common/shadow.glsl", replaced(read_text(root / "common/shadow.glsl"),
                                              "return clamp((view_depth - start) / (max_distance * width), 0.0, 1.0);",
                                              "return 1.0 - clamp((view_depth - start) / (max_distance * width), 0.0, 1.0);"));
  const fs::path out = dir.path() / "results.json", junit = dir.path() / "junit.xml";
  const ToolRun r = run_tool("run --library-root " + root.string() + " --output " + out.string() + " --junit " +
                             junit.string() + " --max-samples 4096 --history off");
  EXPECT_EQ(r.rc, 1) << r.output;
  const json results = json::parse(read_text(out));
  const auto fns = by_id(results);
  for (const char* id : {"sample_cosine_hemisphere", "shadow_distance_fade"}) {
    ASSERT_TRUE(fns.count(id)) << id;
    const json& f = fns.at(id);
    EXPECT_EQ(f["verdict"], "fail") << id;
    EXPECT_EQ(f["judged_by"], "port and code") << id;
    EXPECT_EQ(f["derived"]["verdict"], "pass") << id << ": the driver computes the tree's code within the rules";
    EXPECT_EQ(f["derived"]["port"]["verdict"], "fail") << id << ": the tree's maths are not the port's";
    EXPECT_NE(testcase_of(read_text(junit), id).find("the code and its port compute different maths"), std::string::npos)
        << testcase_of(read_text(junit), id);
  }
  ASSERT_TRUE(fns.count("probe_weight"));
  EXPECT_EQ(fns.at("probe_weight")["judged_by"], "code");
  EXPECT_EQ(fns.at("probe_weight")["verdict"], "pass");
  for (const auto& [id, f] : fns) {
    EXPECT_NE(f["verdict"], "error") << id << ": " << f.value("error", "");
    // No driver failure anywhere: every failure is the tree's maths against a port.
    if (f.contains("derived") && f["derived"].is_object()) {
      EXPECT_NE(f["derived"]["verdict"], "fail") << id;
    }
    // A failure is the tree's maths against a port: found by the derived reference, or, for
    // a scene function (its kernels are not derived), by the port alone where the scene calls
    // a changed function (blend_cascade_shadow fades with shadow_distance_fade).
    if (f["verdict"] == "fail" && f["judged_by"] == "port") {
      EXPECT_EQ(id, "blend_cascade_shadow");
    } else if (f["verdict"] == "fail") {
      EXPECT_EQ(f["derived"]["port"]["verdict"], "fail") << id;
    }
    if (f["verdict"] != "missing") {
      EXPECT_NE(f["judged_by"], "") << id;
    }
  }
  EXPECT_TRUE(results["coverage"]["untested"].empty()) << results["coverage"].dump(1);
}

}  // namespace
}  // namespace sc::testing
