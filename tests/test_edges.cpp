// The values each driver returned closest to the edge of their allowed sets, re-judged by the
// judges of this build (issue 15). A driver's committed results file (golden/results/) keeps,
// per function, the passing values that used the most of their allowed set
// (closest_to_edge). A change to a judge that narrows a set below one of them would fail a
// conformant driver, NVIDIA's included, the next time it runs; this test fails now, on this
// machine, naming the driver, the function, the inputs in hex and the value.
//
// Each value is re-judged as one sample of its function: its own component is the GPU's value,
// the others the reference rounded to nearest (always inside the set), so only the stored
// value can fail.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/registry/registry.h"
#include "harness/report/gate.h"
#include "reference/numerics/ulp.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

float from_hex(const std::string& h) { return std::bit_cast<float>(uint32_t(std::stoul(h, nullptr, 16))); }

struct Rejudged {
  size_t values = 0;
  std::vector<std::string> rejected;
};

// Every closest_to_edge value of one results file, judged again.
Rejudged rejudge(const json& results) {
  Rejudged out;
  const std::string driver = results["driver"].value("driver_id", std::string("?"));
  for (const auto& rec : results["functions"]) {
    const FunctionUnderTest* f = Registry::global().find(rec.value("id", std::string()));
    const GeneratedKernel* k = f ? f->generated() : nullptr;
    if (!k || !k->judge || !k->values || !rec.contains("closest_to_edge")) continue;
    const auto names = f->input_names();
    const int nout = f->output_width();
    for (const auto& v : rec["closest_to_edge"]) {
      // In the signature's order (results version 2), each named as the declaration names it.
      const auto recorded = recorded_inputs(v);
      EXPECT_EQ(recorded.size(), names.size()) << driver << ": " << f->name() << ": the inputs of a closest_to_edge value";
      std::vector<float> in;
      for (size_t i = 0; i < names.size() && i < recorded.size(); ++i) {
        EXPECT_EQ(recorded[i].first, names[i]) << driver << ": " << f->name() << ": input " << i << " out of order";
        in.push_back(from_hex(recorded[i].second));
      }
      if (in.size() != names.size()) continue;
      std::vector<Real> ref(static_cast<size_t>(nout));
      k->values(in.data(), ref.data());
      std::vector<float> gpu(static_cast<size_t>(nout));
      for (int c = 0; c < nout; ++c) gpu[size_t(c)] = nearest_float(double(ref[size_t(c)]));
      const int c = v["component"].get<int>();
      gpu[size_t(c)] = from_hex(v["gpu"].get<std::string>());
      Judgement j;
      k->judge(in.data(), gpu.data(), v["sample"].get<uint64_t>(), 1, j);
      ++out.values;
      if (j.failed) {
        std::string inputs;
        for (size_t i = 0; i < names.size(); ++i) inputs += (i ? ", " : "") + names[i] + "=" + recorded[i].second;
        out.rejected.push_back(driver + ": " + f->name() + "(" + inputs + ")[" + std::to_string(c) + "] = " +
                               v["gpu"].get<std::string>() + ", which used " + std::to_string(v.value("used_pct", 0)) +
                               " % of its allowed set [" + v["allowed"][0].get<std::string>() + ", " +
                               v["allowed"][1].get<std::string>() + "] when the driver ran, is rejected now");
      }
    }
  }
  return out;
}

TEST(Edges, EveryDriversClosestValuesStillPass) {
  size_t files = 0, values = 0;
  for (const auto& e : fs::directory_iterator(fs::path(SHADERCONF_SOURCE_DIR) / "golden" / "results")) {
    if (e.path().extension() != ".json") continue;
    ++files;
    const Rejudged r = rejudge(json::parse(read_text(e.path())));
    values += r.values;
    for (const auto& line : r.rejected) ADD_FAILURE() << line;
  }
  EXPECT_GT(files, 0u);
  // The lavapipe file carries them (regenerated with the run that added the list); a driver's
  // file from before it has none, and says so by contributing nothing.
  EXPECT_GT(values, 1000u) << "hardly any closest_to_edge values to re-judge in golden/results/";
}

// The check catches a judge that became too strict: a stored value moved one float past the
// edge it was close to is rejected, named with its driver and inputs.
TEST(Edges, AValuePastTheEdgeIsRejectedAndNamed) {
  const json results = json::parse(read_text(fs::path(SHADERCONF_SOURCE_DIR) / "golden" / "results" / "MESA_LLVMPIPE.json"));
  json moved = results;
  size_t planted = 0;
  for (auto& rec : moved["functions"]) {
    if (rec.value("id", std::string()) != "D_GGX" || !rec.contains("closest_to_edge")) continue;
    for (auto& v : rec["closest_to_edge"]) {
      const float g = from_hex(v["gpu"]), lo = from_hex(v["allowed"][0]), hi = from_hex(v["allowed"][1]);
      const float past = std::fabs(g - hi) < std::fabs(g - lo) ? std::nextafter(hi, INFINITY) : std::nextafter(lo, -INFINITY);
      char buf[16];
      std::snprintf(buf, sizeof buf, "0x%08x", std::bit_cast<uint32_t>(past));
      v["gpu"] = buf;
      ++planted;
    }
  }
  ASSERT_GT(planted, 0u);
  const Rejudged r = rejudge(moved);
  EXPECT_EQ(r.rejected.size(), planted);
  ASSERT_FALSE(r.rejected.empty());
  EXPECT_EQ(r.rejected.front().rfind("MESA_LLVMPIPE: D_GGX(NdotH=0x", 0), 0u) << r.rejected.front();
  EXPECT_NE(r.rejected.front().find("is rejected now"), std::string::npos) << r.rejected.front();
}

}  // namespace
}  // namespace sc::testing
