// A FunctionResult in bytes and back, whole: how `shaderconf run`'s worker process (the one
// that owns the Vulkan device, harness/run/run_session.h) hands each result to its parent, which prints
// the row, writes the results file, the JUnit and the history from it exactly as from a result
// made in its own process. Every field travels, the statistics' buckets included, so that no
// reader downstream (percentiles, histograms, the worst and closest values, report()) can tell
// the difference; a field added to a result type fails to compile here until it travels too.
//
// The bytes are for a process forked from the same binary: native byte order and layout, no
// versioning. Judgement::allowed_log (a pointer into the sender's memory, set only by the
// golden images' own runs) does not travel: it arrives null.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "harness/core/device_info.h"
#include "harness/judge/stats.h"
#include "harness/registry/result.h"

namespace sc {

// Appends fixed-size values and length-prefixed strings.
class WireWriter {
 public:
  void u64(uint64_t v) { raw(&v, sizeof v); }
  void f64(double v) { raw(&v, sizeof v); }
  void boolean(bool v) { u64(v ? 1 : 0); }
  void text(std::string_view s) {
    u64(s.size());
    bytes_.append(s.data(), s.size());
  }
  void raw(const void* p, size_t n) {
    if (n) bytes_.append(static_cast<const char*>(p), n);  // an empty list's data() may be null
  }
  const std::string& bytes() const { return bytes_; }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

// Reads what WireWriter wrote, in the same order; throws sc::Error on bytes that end early
// (a worker killed while it wrote) rather than reading past them.
class WireReader {
 public:
  explicit WireReader(std::string_view bytes) : rest_(bytes) {}
  uint64_t u64();
  double f64();
  bool boolean() { return u64() != 0; }
  std::string text();
  void raw(void* p, size_t n);
  bool done() const { return rest_.empty(); }

 private:
  std::string_view rest_;
};

void put(WireWriter& w, const DeviceInfo& d);
void get(WireReader& r, DeviceInfo& d);
void put(WireWriter& w, const Judgement& j);
void get(WireReader& r, Judgement& j);
void put(WireWriter& w, const FunctionResult& f);
void get(WireReader& r, FunctionResult& f);

std::string result_to_bytes(const FunctionResult& r);
// Throws sc::Error when the bytes are not one whole result.
FunctionResult result_from_bytes(std::string_view bytes);

// ErrorStats' private buckets (the one friend of ErrorStats).
struct ErrorStatsWire {
  static void put(WireWriter& w, const ErrorStats& s);
  static void get(WireReader& r, ErrorStats& s);
  // Every field equal, the private ones included (for the round-trip test).
  static bool identical(const ErrorStats& a, const ErrorStats& b);
};

}  // namespace sc
