// Strict validation of the documents the gate, the baselines, the history and `drivers` read:
// results files ("shaderconf-results", harness/report/results.h) and baselines
// ("shaderconf-baseline", harness/report/gate.h). Every reader validates before it reads a field, so
// a document of the wrong shape or with forged numbers is an sc::Error naming the file and
// the JSON path of the field (which the CLI turns into exit 2), never a silent 0, a wrapped
// integer, undefined behaviour or an abort.
//
// The published form of the same rules is schema/results.schema.json (JSON Schema 2020-12),
// which ctest checks against real output. What a JSON Schema cannot say is checked here only:
// unique function ids, duplicate object keys, failed <= values.
//
// What is required is what the gate reads (id, file, verdict, samples, values, failed,
// stats.max_ulp, stats.p999_ulp, stats.nonfinite); every other field the results file
// documents is optional, but of its documented type when present. Unknown keys are allowed:
// the results file's keys only ever grow (docs/results-format.md).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace sc {

inline constexpr const char* kResultsFormat = "shaderconf-results";
inline constexpr const char* kBaselineFormat = "shaderconf-baseline";
// kResultsVersion of harness/report/results.h (not included here: it pulls in Vulkan, and the fuzz
// target links this file alone); tests/test_schema.cpp checks that the two agree.
inline constexpr int kResultsFormatVersion = 2;
// The oldest version still read: version 1 differs only in the form of a value's inputs (an
// object by name, where 2 has a list in the signature's order), and the history keeps its
// documents, so the dashboard and `history import` read both.
inline constexpr int kOldestResultsVersion = 1;

// Throws sc::Error "<source>: <path>: <what>, got <value>" for the first violation, e.g.
// `results.json: functions[3].stats.max_ulp: expected a non-negative integer, got "abc"`.
void validate_results(const nlohmann::json& doc, const std::string& source);
void validate_baseline(const nlohmann::json& doc, const std::string& source);

// A Vulkan driver ID as the results file names it (VkDriverId without its prefix,
// "MESA_LLVMPIPE"): ^[A-Z0-9_]+$. It names the baseline file, so nothing else may pass.
bool valid_driver_id(const std::string& id);

// JSON text to a document, refusing duplicate object keys (nlohmann keeps the last of two
// silently: a baseline listing a function twice would pass on its second record).
nlohmann::json parse_json_strictly(const std::string& text, const std::string& source);
// A regular file (not a directory, which std::ifstream opens and reads as empty on Linux)
// parsed strictly; then, for the last two, validated.
nlohmann::json read_json_strictly(const std::filesystem::path& path);
nlohmann::json read_results_file(const std::filesystem::path& path);
nlohmann::json read_baseline_file(const std::filesystem::path& path);

// Text from bytes that may not be UTF-8, for every document the harness writes (results,
// baselines, the history, JUnit XML, Markdown, the dashboard's HTML): a path is bytes on Linux,
// so a library root, a .glsl file or an include directory may have a Latin-1 or broken name,
// and so may a message that quotes one. Valid UTF-8 comes back unchanged. Each byte that is
// not part of a well-formed UTF-8 sequence (RFC 3629: no overlong form, no surrogate, nothing
// above U+10FFFF; what nlohmann's dump() accepts) becomes the four characters \xFF, its value
// in upper-case hex: readable, and valid in every format (dump() throws on an invalid byte, an
// XML parser refuses the whole file). Not reversible, by choice: a backslash is not escaped,
// so that a valid name is never changed, and a name holding the text \xFF reads as one
// holding the byte.
std::string utf8_text(std::string_view bytes);
// Every string and object key of `doc` through utf8_text, in place: what a writer does to a
// document built from paths before it dumps it.
void make_utf8(nlohmann::json& doc);

}  // namespace sc
