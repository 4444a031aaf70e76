// harness/report/drivers.h: results files of two drivers side by side.
#include <gtest/gtest.h>

#include "harness/report/drivers.h"
#include "harness/core/error.h"

namespace sc {
namespace {

nlohmann::json doc(const std::string& driver_id, const std::string& info, nlohmann::json functions) {
  return {{"format", "shaderconf-results"},
          {"version", 1},
          {"driver", {{"driver_id", driver_id}, {"driver_info", info}}},
          {"functions", std::move(functions)}};
}

nlohmann::json fn(const std::string& id, uint64_t max, uint64_t p999, int used, const std::string& verdict = "pass") {
  return {{"id", id},
          {"file", "common/brdf.glsl"},
          {"samples", 1024},
          {"values", 1024},
          {"failed", verdict == "pass" ? 0 : 3},
          {"verdict", verdict},
          {"stats", {{"max_ulp", max}, {"p999_ulp", p999}, {"nonfinite", 0}}},
          {"used", {{"p99_pct", used}}}};
}

TEST(Drivers, one_row_per_function_and_a_column_group_per_driver) {
  const auto a = doc("MESA_LLVMPIPE", "Mesa 22.3.6", {fn("D_GGX", 2807, 1736, 9), fn("rotate_y", 2, 1, 34)});
  const auto b = doc("NVIDIA_PROPRIETARY", "550.54", {fn("rotate_y", 3, 2, 40, "fail"), fn("extra", 1, 1, 1)});
  const std::string t = driver_table_markdown({a, b});
  EXPECT_NE(t.find("| function | MESA_LLVMPIPE Mesa 22.3.6 max |"), std::string::npos) << t;
  EXPECT_NE(t.find("NVIDIA_PROPRIETARY 550.54 used |"), std::string::npos) << t;
  // D_GGX: only the first driver ran it.
  EXPECT_NE(t.find("| D_GGX | 2807 | 1736 | 9% | - | - | - |"), std::string::npos) << t;
  // A failing function shows its verdict beside its numbers.
  EXPECT_NE(t.find("| rotate_y | 2 | 1 | 34% | 3 (fail) | 2 | 40% |"), std::string::npos) << t;
  EXPECT_NE(t.find("| extra | - | - | - | 1 | 1 | 1% |"), std::string::npos) << t;
  // Rows in the order of the first document, then the functions only later ones have.
  EXPECT_LT(t.find("D_GGX"), t.find("rotate_y"));
  EXPECT_LT(t.find("rotate_y"), t.find("extra"));
}

TEST(Drivers, a_file_that_is_not_a_results_file_is_an_error) {
  EXPECT_THROW(driver_table_markdown({nlohmann::json{{"format", "shaderconf-baseline"}}}), Error);
  EXPECT_THROW(driver_table_markdown({}), Error);
  // Issue 12: valid JSON of the wrong shape (driver.at() and stats.value() aborted on these).
  EXPECT_THROW(driver_table_markdown({nlohmann::json::array()}), Error);
  auto a = doc("MESA_LLVMPIPE", "Mesa", {fn("D_GGX", 1, 1, 1)});
  a["driver"] = "x";
  EXPECT_THROW(driver_table_markdown({a}), Error);
  a = doc("MESA_LLVMPIPE", "Mesa", {fn("D_GGX", 1, 1, 1)});
  a["functions"][0]["stats"]["max_ulp"] = "abc";
  EXPECT_THROW(driver_table_markdown({a}), Error);
}

TEST(Drivers, text_from_the_results_is_escaped) {
  const std::string t = driver_table_markdown({doc("MESA_LLVMPIPE", "Mesa | <b>", {fn("a|b", 1, 1, 1)})});
  EXPECT_NE(t.find("MESA_LLVMPIPE Mesa \\| \\<b\\> max"), std::string::npos) << t;
  EXPECT_NE(t.find("| a\\|b |"), std::string::npos) << t;
}

}  // namespace
}  // namespace sc
