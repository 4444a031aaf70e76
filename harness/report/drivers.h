// The same functions on several drivers, side by side: per function, the maximum and p99.9
// distance from the reference in ULP and the share of the allowed set each driver used (p99
// of the per-value usage, percent of the way from the reference to the edge of the set), from
// their results files. `shaderconf drivers` prints it as Markdown (docs/other-drivers.md); the table of the
// two drivers is its output.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sc {

// One column group per results document, in the order given; one row per function id, in the
// order of the first document that has it. A function a driver did not run shows "-"; one
// that failed there shows its verdict beside its numbers.
std::string driver_table_markdown(const std::vector<nlohmann::json>& results);

}  // namespace sc
