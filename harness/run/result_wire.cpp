#include "harness/run/result_wire.h"

#include <cstring>
#include <type_traits>

#include "harness/core/error.h"

namespace sc {

uint64_t WireReader::u64() {
  uint64_t v = 0;
  raw(&v, sizeof v);
  return v;
}

double WireReader::f64() {
  double v = 0;
  raw(&v, sizeof v);
  return v;
}

std::string WireReader::text() {
  const uint64_t n = u64();
  if (n > rest_.size()) throw Error("a worker's result ends inside a string");
  std::string s(rest_.substr(0, size_t(n)));
  rest_.remove_prefix(size_t(n));
  return s;
}

void WireReader::raw(void* p, size_t n) {
  if (n > rest_.size()) throw Error("a worker's result ends early");
  if (n == 0) return;  // an empty list's data() may be null, which memcpy may not be given even for 0 bytes
  std::memcpy(p, rest_.data(), n);
  rest_.remove_prefix(n);
}

namespace {

// The values of the lists a Judgement keeps hold only numbers: they travel as their bytes.
static_assert(std::is_trivially_copyable_v<SampleFailure>);
static_assert(std::is_trivially_copyable_v<UlpHistogram>);

void put(WireWriter& w, const std::vector<SampleFailure>& v) {
  w.u64(v.size());
  w.raw(v.data(), v.size() * sizeof(SampleFailure));
}
void get(WireReader& r, std::vector<SampleFailure>& v) {
  const uint64_t n = r.u64();
  if (n > (uint64_t(1) << 32)) throw Error("a worker's result holds an impossible list length");
  v.resize(size_t(n));
  r.raw(v.data(), v.size() * sizeof(SampleFailure));
}

void put(WireWriter& w, const std::vector<std::string>& v) {
  w.u64(v.size());
  for (const auto& s : v) w.text(s);
}
void get(WireReader& r, std::vector<std::string>& v) {
  const uint64_t n = r.u64();
  v.clear();
  for (uint64_t i = 0; i < n; ++i) v.push_back(r.text());
}

void put(WireWriter& w, const std::optional<Verdict>& v) {
  w.boolean(v.has_value());
  w.u64(v ? uint64_t(*v) : 0);
}
void get(WireReader& r, std::optional<Verdict>& v) {
  const bool has = r.boolean();
  const auto x = Verdict(r.u64());
  v = has ? std::optional<Verdict>(x) : std::nullopt;
}

}  // namespace

void ErrorStatsWire::put(WireWriter& w, const ErrorStats& s) {
  // Named as a whole: a member added to ErrorStats makes this binding fail to compile until
  // it travels too.
  const auto& [count, max, sum, fine, hist] = s;
  w.u64(count);
  w.u64(max);
  w.raw(&sum, sizeof sum);
  // The bucket counts, most of them zero: only the others travel, with their index.
  uint64_t nonzero = 0;
  for (const uint64_t c : fine) nonzero += c != 0;
  w.u64(fine.size());
  w.u64(nonzero);
  for (size_t i = 0; i < fine.size(); ++i)
    if (fine[i]) {
      w.u64(i);
      w.u64(fine[i]);
    }
  w.raw(&hist, sizeof hist);
}

void ErrorStatsWire::get(WireReader& r, ErrorStats& s) {
  auto& [count, max, sum, fine, hist] = s;
  count = r.u64();
  max = r.u64();
  r.raw(&sum, sizeof sum);
  const uint64_t size = r.u64(), nonzero = r.u64();
  if (size != fine.size() || nonzero > size) throw Error("a worker's result holds statistics of another layout");
  std::fill(fine.begin(), fine.end(), 0);
  for (uint64_t k = 0; k < nonzero; ++k) {
    const uint64_t i = r.u64();
    if (i >= size) throw Error("a worker's result holds a bucket out of range");
    fine[size_t(i)] = r.u64();
  }
  r.raw(&hist, sizeof hist);
}

bool ErrorStatsWire::identical(const ErrorStats& a, const ErrorStats& b) {
  return a.count_ == b.count_ && a.max_ == b.max_ && a.sum_ == b.sum_ && a.fine_ == b.fine_ &&
         a.hist_.finite == b.hist_.finite && a.hist_.nonfinite == b.hist_.nonfinite;
}

void put(WireWriter& w, const DeviceInfo& d) {
  const auto& [name, driver_name, driver_info, driver_version, api_version, driver_id, preserve] = d;
  for (const auto* s : {&name, &driver_name, &driver_info, &driver_version, &api_version, &driver_id}) w.text(*s);
  w.boolean(preserve);
}

void get(WireReader& r, DeviceInfo& d) {
  auto& [name, driver_name, driver_info, driver_version, api_version, driver_id, preserve] = d;
  for (auto* s : {&name, &driver_name, &driver_info, &driver_version, &api_version, &driver_id}) *s = r.text();
  preserve = r.boolean();
}

// Judgement has private members (a cache of 1 / ulp(abs_floor), made again on first use), so
// it cannot be named as a whole; its size stands for its list of members instead. Where this
// fails, a member was added: carry it below, then update the size.
#if defined(__x86_64__) || defined(__aarch64__)
static_assert(sizeof(Judgement) == 1184, "Judgement changed: carry its new member in put/get(Judgement)");
#endif

void put(WireWriter& w, const Judgement& j) {
  w.f64(j.abs_floor);
  for (const auto* s : {&j.stats, &j.width, &j.usage}) ErrorStatsWire::put(w, *s);
  for (const uint64_t v : {j.values, j.failed, j.failed_nonfinite, j.unconstrained, j.width_values}) w.u64(v);
  for (const auto* v : {&j.worst, &j.largest, &j.closest}) put(w, *v);
  w.boolean(j.derived_values);
  put(w, j.findings);
}

void get(WireReader& r, Judgement& j) {
  j.abs_floor = r.f64();
  j.allowed_log = nullptr;  // the sender's memory
  for (auto* s : {&j.stats, &j.width, &j.usage}) ErrorStatsWire::get(r, *s);
  for (auto* v : {&j.values, &j.failed, &j.failed_nonfinite, &j.unconstrained, &j.width_values}) *v = r.u64();
  for (auto* v : {&j.worst, &j.largest, &j.closest}) get(r, *v);
  j.derived_values = r.boolean();
  get(r, j.findings);
}

void put(WireWriter& w, const DerivedJudgement& d) {
  const auto& [verdict, note, samples, underived, gpu, port, port_values, current_sets] = d;
  put(w, verdict);
  w.text(note);
  w.u64(samples);
  w.u64(underived);
  put(w, gpu);
  put(w, port);
  put(w, port_values);
  static_assert(std::is_trivially_copyable_v<AllowedFloats>);
  w.u64(current_sets.size());
  w.raw(current_sets.data(), current_sets.size() * sizeof(AllowedFloats));
}

void get(WireReader& r, DerivedJudgement& d) {
  auto& [verdict, note, samples, underived, gpu, port, port_values, current_sets] = d;
  get(r, verdict);
  note = r.text();
  samples = r.u64();
  underived = r.u64();
  get(r, gpu);
  get(r, port);
  get(r, port_values);
  const uint64_t sets = r.u64();
  if (sets > (uint64_t(1) << 20)) throw Error("a worker's result has a list of " + std::to_string(sets) + " sets");
  current_sets.resize(size_t(sets));
  r.raw(current_sets.data(), current_sets.size() * sizeof(AllowedFloats));
}

void put(WireWriter& w, const FunctionResult& f) {
  // Named as a whole: a member added to FunctionResult makes this binding fail to compile
  // until it travels too.
  const auto& [id, function, file, device, samples, judgement, strict, verdict, spec_verdict, strict_verdict,
               strict_note, derived, against, error, wall_s, compile_s, setup_s, dispatch_s, judge_s] = f;
  for (const auto* s : {&id, &function, &file}) w.text(*s);
  put(w, device);
  w.u64(samples);
  put(w, judgement);
  put(w, strict);
  w.u64(uint64_t(verdict));
  put(w, spec_verdict);
  put(w, strict_verdict);
  w.text(strict_note);
  put(w, derived);
  put(w, against);
  w.text(error);
  for (const double t : {wall_s, compile_s, setup_s, dispatch_s, judge_s}) w.f64(t);
}

void get(WireReader& r, FunctionResult& f) {
  auto& [id, function, file, device, samples, judgement, strict, verdict, spec_verdict, strict_verdict, strict_note,
         derived, against, error, wall_s, compile_s, setup_s, dispatch_s, judge_s] = f;
  for (auto* s : {&id, &function, &file}) *s = r.text();
  get(r, device);
  samples = r.u64();
  get(r, judgement);
  get(r, strict);
  verdict = Verdict(r.u64());
  get(r, spec_verdict);
  get(r, strict_verdict);
  strict_note = r.text();
  get(r, derived);
  get(r, against);
  error = r.text();
  for (double* t : {&wall_s, &compile_s, &setup_s, &dispatch_s, &judge_s}) *t = r.f64();
}

std::string result_to_bytes(const FunctionResult& r) {
  WireWriter w;
  put(w, r);
  return w.take();
}

FunctionResult result_from_bytes(std::string_view bytes) {
  WireReader r(bytes);
  FunctionResult f;
  get(r, f);
  if (!r.done()) throw Error("a worker's result has bytes past its end");
  return f;
}

}  // namespace sc
