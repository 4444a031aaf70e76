// libFuzzer target for the readers of results files and baselines (issue 12): every byte
// string goes through the strict parser and the validators, and whatever they let through
// goes through everything that reads such documents (the gate both ways, flakes, baselines
// and their update lines, the drivers table, the Markdown). The only acceptable failure is an
// sc::Error, which the CLI turns into exit 2; any other exception escapes and aborts, and
// AddressSanitizer and UndefinedBehaviorSanitizer (float-to-integer overflow included) report
// the rest. Built and run by `tools/bootstrap fuzz` from tests/fuzz/corpus/ (real results
// files and baselines, and wrong-shaped ones made by hand); it links harness/report/gate.cpp,
// gate_render.cpp, results_model.cpp, schema.cpp, drivers.cpp and junit.cpp only (the gate's
// JUnit reads the documents too): no Vulkan, no SQLite.
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "harness/report/drivers.h"
#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/results_model.h"
#include "harness/report/schema.h"

namespace {

using nlohmann::json;

// A small valid results file and its baseline, the other side of each comparison.
json record(const std::string& id, const std::string& verdict, uint64_t failed) {
  return {{"id", id},
          {"function", id},
          {"file", "common/brdf.glsl"},
          {"samples", 4096},
          {"values", 4096},
          {"failed", failed},
          {"verdict", verdict},
          {"stats", {{"max_ulp", 2807}, {"p999_ulp", 1734}, {"nonfinite", 0}}},
          {"dispatch_s", 0.011}};
}

const json& reference_results() {
  static const json r = {{"format", "shaderconf-results"},
                         {"version", 1},
                         {"driver", {{"driver_id", "MESA_LLVMPIPE"}, {"driver_name", "llvmpipe"}, {"driver_info", "Mesa"}}},
                         {"functions", {record("D_GGX", "pass", 0), record("Fd_Lambert", "fail", 3)}}};
  return r;
}
const json& reference_baseline() {
  static const json b = sc::make_baseline(reference_results(), json());
  return b;
}

// Runs `f`; an sc::Error is a refusal with a message, which is what a wrong input must get.
template <class F>
void refused_or_done(F&& f) {
  try {
    f();
  } catch (const sc::Error&) {
  }
}

// The same document with another document's driver, so that the gate gets past the driver
// check and compares.
json with_driver_of(json doc, const json& other) {
  if (other.is_object() && other.contains("driver")) doc["driver"] = other["driver"];
  else doc.erase("driver");
  return doc;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  json doc;
  try {
    doc = sc::parse_json_strictly(std::string(reinterpret_cast<const char*>(data), size), "input");
  } catch (const sc::Error&) {
    return 0;
  }

  // Unvalidated, straight into every reader: each validates first.
  refused_or_done([&] { sc::gate(reference_baseline(), doc).table(); });
  refused_or_done([&] { sc::gate(doc, reference_results()).table(); });
  refused_or_done([&] { sc::make_baseline(doc, json()); });
  refused_or_done([&] { sc::make_baseline(reference_results(), doc); });
  refused_or_done([&] { sc::flakes(doc, reference_results()); });
  refused_or_done([&] { sc::driver_table_markdown({doc, reference_results()}); });
  refused_or_done([&] { sc::driver_key(doc); });

  // A valid results file: everything that reads one, against itself and the reference.
  refused_or_done([&] {
    const sc::ResultsDocument read = sc::parse_results(doc, "input");
    read.selected_ids();
    for (const auto& f : read.functions) sc::worst_samples(f, 3);
    const json own = sc::make_baseline(doc, json());
    const sc::GateReport r = sc::gate(own, doc, "own.json", "input");
    r.table();
    r.markdown("d.html");
    r.junit("2026-01-01T00:00:00Z");
    sc::flakes(doc, doc);
    sc::describe_baseline_update(own, sc::make_baseline(doc, own));
    const json ref = with_driver_of(reference_results(), doc);
    sc::gate(sc::make_baseline(ref, json()), doc).markdown("d.html");
    sc::describe_baseline_update(sc::make_baseline(ref, json()), own);
    sc::driver_table_markdown({doc, ref});
  });

  // A valid baseline: the gate and an update from it.
  refused_or_done([&] {
    sc::parse_baseline(doc, "input");
    const json res = with_driver_of(reference_results(), doc);
    const sc::GateReport r = sc::gate(doc, res, "input");
    r.table();
    r.markdown("d.html");
    r.junit("2026-01-01T00:00:00Z");
    sc::describe_baseline_update(doc, sc::make_baseline(res, doc));
  });
  return 0;
}
