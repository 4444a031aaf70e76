#include "harness/results.h"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <fstream>

#include "harness/error.h"

namespace sc {

namespace {

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"max_ulp", s.max_ulp()},          {"mean_ulp", s.mean_ulp()},
          {"p50_ulp", s.percentile(0.5)},    {"p99_ulp", s.percentile(0.99)},
          {"p999_ulp", s.percentile(0.999)}, {"nonfinite", s.nonfinite()}};
}

nlohmann::json histogram_json(const UlpHistogram& h) {
  nlohmann::json bins = nlohmann::json::array(), counts = nlohmann::json::array();
  for (int i = 0; i < UlpHistogram::kFiniteBins; ++i) {
    bins.push_back(UlpHistogram::label(i));
    counts.push_back(h.finite[size_t(i)]);
  }
  return {{"bins", bins}, {"counts", counts}, {"nonfinite", h.nonfinite}};
}

nlohmann::json device_json(const DeviceInfo& d) {
  return {{"device", d.name},
          {"driver_name", d.driver_name},
          {"driver_info", d.driver_info},
          {"driver_version", d.driver_version},
          {"driver_id", driver_id_name(d.driver_id)},
          {"api_version", d.api_version}};
}

}  // namespace

const char* driver_id_name(VkDriverId id) {
  switch (id) {
    case VK_DRIVER_ID_MESA_LLVMPIPE: return "MESA_LLVMPIPE";
    case VK_DRIVER_ID_NVIDIA_PROPRIETARY: return "NVIDIA_PROPRIETARY";
    case VK_DRIVER_ID_AMD_PROPRIETARY: return "AMD_PROPRIETARY";
    case VK_DRIVER_ID_MESA_RADV: return "MESA_RADV";
    case VK_DRIVER_ID_INTEL_OPEN_SOURCE_MESA: return "INTEL_OPEN_SOURCE_MESA";
    case VK_DRIVER_ID_INTEL_PROPRIETARY_WINDOWS: return "INTEL_PROPRIETARY_WINDOWS";
    case VK_DRIVER_ID_MOLTENVK: return "MOLTENVK";
    default: return "OTHER";
  }
}

nlohmann::json to_json(const FunctionResult& r, const FunctionUnderTest& f) {
  const Judgement& j = r.judgement;
  const auto names = f.input_names();
  auto samples_json = [&](const std::vector<SampleFailure>& list) {
  nlohmann::json worst = nlohmann::json::array();
  for (const auto& w : list) {
    nlohmann::json in = nlohmann::json::object();
    for (size_t i = 0; i < w.inputs.size() && i < names.size(); ++i) in[names[i]] = hex(w.inputs[i]);
    worst.push_back({{"sample", w.sample},
                     {"component", w.component},
                     {"inputs", in},
                     {"gpu", hex(w.gpu)},
                     {"reference", w.reference},
                     {"allowed", {hex(w.allowed.first), hex(w.allowed.last)}},
                     {"ulps_from_reference", w.ulps_from_reference},
                     {"ulps_outside", w.ulps_outside}});
  }
  return worst;
  };
  return {{"function", r.function},
          {"id", r.id},
          {"file", r.file},
          {"driver", r.device.driver_name + " " + r.device.driver_info},
          {"device", r.device.name},
          {"samples", r.samples},
          {"values", j.values},
          {"stats", stats_json(j.stats)},
          {"abs_floor", j.abs_floor},
          {"histogram", histogram_json(j.stats.histogram())},
          {"allowed",
           {{"judge", "interval"},
            {"width_p50_ulp", j.width.percentile(0.5)},
            {"width_p99_ulp", j.width.percentile(0.99)},
            {"width_max_ulp", j.width.max_ulp()},
            {"width_sample_stride", Judgement::kWidthStride},
            {"width_values", j.width_values},
            {"unconstrained", j.unconstrained}}},
          {"used",
           {{"p50_pct", j.usage.percentile(0.5)},
            {"p99_pct", j.usage.percentile(0.99)},
            {"max_pct", j.usage.max_ulp()}}},
          {"failed", j.failed},
          {"failed_nonfinite", j.failed_nonfinite},
          {"spec_verdict", r.spec_verdict},
          {"strict",
           {{"verdict", r.strict_verdict},
            {"note", r.strict_note},
            {"values", r.strict.values},
            {"failed", r.strict.failed},
            {"worst", samples_json(r.strict.worst)}}},
          {"worst", samples_json(j.worst)},
          {"largest_errors", samples_json(j.largest)},
          {"verdict", r.verdict},
          {"error", r.error},
          {"wall_s", r.wall_s},
          {"compile_s", r.compile_s},
          {"setup_s", r.setup_s},
          {"dispatch_s", r.dispatch_s},
          {"judge_s", r.judge_s}};
}

nlohmann::json results_document(
    const RunInfo& run, const DeviceInfo& device,
    const std::vector<std::pair<const FunctionUnderTest*, FunctionResult>>& results) {
  nlohmann::json fns = nlohmann::json::array();
  int passed = 0, failed = 0, errors = 0;
  for (const auto& [f, r] : results) {
    fns.push_back(to_json(r, *f));
    (r.verdict == "pass" ? passed : r.verdict == "fail" ? failed : errors)++;
  }
  return {{"format", "shaderconf-results"},
          {"version", kResultsVersion},
          {"created", run.started},
          {"library_root", run.library_root},
          {"driver", device_json(device)},
          {"glslang", Compiler::glslang_version()},
          {"summary",
           {{"functions", results.size()},
            {"passed", passed},
            {"failed", failed},
            {"errors", errors},
            {"wall_s", run.wall_s},
            {"startup_s", run.startup_s}}},
          {"functions", fns}};
}

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  const fs::path tmp = path.string() + ".tmp." + std::to_string(getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << content;
    f.flush();
    if (!f) {
      fs::remove(tmp, ec);
      throw Error("cannot write " + tmp.string());
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("cannot rename results into " + path.string() + ": " + ec.message());
  }
}

std::string iso_time_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace sc
