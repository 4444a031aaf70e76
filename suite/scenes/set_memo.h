// Allowed sets of a scene, kept for the life of the process and found by everything they are
// computed from.
//
// A scene's sets are a function of its inputs alone: the shadow map's texels, the uniform
// block, the receiver plane, the device's sub-texel bits. They never depend on the GPU's
// values. `shaderconf mutate` runs the same scenes once for every mutant of common/shadow.glsl,
// all in one worker process, and the reference (49 taps of box lookups a pixel for PCSS, four
// cascades of it for the blend) was most of the campaign's time (issue 30: "the observers'
// work is shared"). A plain `run` computes each scene once, as before.
//
// The key is every byte the sets are computed from, compared whole, never a hash of them: a
// collision would hand one scene another's sets, a pass the GPU did not earn. Bytes that differ
// where the values do not (padding, -0 against 0) only miss the memo and compute the sets again.
#pragma once

#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "reference/texture/sampling.h"

namespace sc::scene {

class SetKey {
 public:
  explicit SetKey(const char* what) : bytes_(what) { bytes_.push_back('\0'); }
  template <class T>
  SetKey& add(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "a key part is its bytes");
    append(&value, sizeof value);
    return *this;
  }
  SetKey& add(const ref::Texture2DArray& t) {
    add(t.width).add(t.height).add(t.layers).add(t.border);
    append(t.texels.data(), t.texels.size() * sizeof(float));
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void append(const void* p, size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

// The sets of `key`, computed by `compute` the first time and kept. Thread-safe; a compute
// that throws keeps nothing.
template <class T>
std::shared_ptr<const std::vector<T>> memo_sets(const SetKey& key, const std::function<std::vector<T>()>& compute) {
  static std::mutex m;
  static std::map<std::string, std::shared_ptr<const std::vector<T>>> kept;
  {
    const std::lock_guard<std::mutex> lock(m);
    if (const auto it = kept.find(key.bytes()); it != kept.end()) return it->second;
  }
  auto sets = std::make_shared<const std::vector<T>>(compute());
  const std::lock_guard<std::mutex> lock(m);
  return kept.emplace(key.bytes(), std::move(sets)).first->second;
}

}  // namespace sc::scene
