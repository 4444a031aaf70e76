// get_shading_normal on a real BC5 normal map decoded by the driver: the main job's
// get_shading_normal_bc5_texture row (suite/normal.cpp) and tests/test_normal.cpp run this
// one check (bc5_normals.cpp; the map and its encoder in bc5_scene.cpp), recording every
// value into the run's Judgement (scene_record.h). Each texel's RG is judged as a conformant
// BC4 decoder may return it (reference/texture/bc5.h), and the normal against the allowed set
// of get_shading_normal over that decode range (the port on Interval); the driver's measured
// palette, per code in codes of 1/255 from the exact fraction, comes back as findings for its
// results record.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "harness/registry/registry.h"

namespace sc::scene {

// One BC4 channel block (8 bytes): endpoints e0, e1 and the 16 texel codes (row-major 4 x 4),
// packed as the Data Format Specification lays them out (48-bit little-endian field, texel
// (x, y) at bit 3 (4 y + x)).
std::array<uint8_t, 8> bc4_block(int e0, int e1, const std::array<int, 16>& codes);
std::string block_hex(const uint8_t* block16);
// The test map: see bc5_scene.cpp.
std::vector<uint8_t> bc5_normal_map(int bw, int bh);

// What the check measured beside the values it recorded into the run's Judgement (components
// 0-2 the normal, 3-4 the decoded RG; inputs (x, y); the measured palette, one finding per
// BC4 mode): how many of each kind were wrong, and how far the driver went. Its kernel is the
// run's (SceneRun::kernel: common/normal.glsl as the judged library places it, with the
// textures[] array of its bindings).
struct Bc5NormalCheck {
  size_t bad_decode = 0;  // decoded channels outside a conformant decode
  size_t bad = 0;         // normal components outside the set over that decode
  size_t bad_own = 0;     // normal components outside the set of the GPU's own texel (a property)
  size_t bad_blocks = 0;  // block channels whose palette is out of order (a property)
  size_t beyond_one_code = 0;
  double worst_decode = 0, worst_use = 0, worst_abs = 0;
};
Bc5NormalCheck check_bc5_normals(const SceneRun& run);

}  // namespace sc::scene
