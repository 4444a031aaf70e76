// See suite/scenes/bc5_scene.h.
#include "suite/scenes/bc5_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "reference/texture/bc5.h"

namespace sc::scene {

std::array<uint8_t, 8> bc4_block(int e0, int e1, const std::array<int, 16>& codes) {
  std::array<uint8_t, 8> b{uint8_t(e0), uint8_t(e1)};
  uint64_t bits = 0;
  for (int i = 0; i < 16; ++i) bits |= uint64_t(codes[size_t(i)] & 7) << (3 * i);
  for (int i = 0; i < 6; ++i) b[size_t(2 + i)] = uint8_t(bits >> (8 * i));
  return b;
}

// A BC4 encoder for 16 values of [0, 1]: the extremes rounded to 8 bits as endpoints, in the
// eight-value mode (e0 > e1) or the six-value one (e0 <= e1), each texel the code whose value
// (by the reference decoder) is nearest.
namespace {
std::array<uint8_t, 8> encode_bc4(const std::array<double, 16>& v, bool six_value_mode) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const int a = int(std::lround(*lo * 255)), b = int(std::lround(*hi * 255));
  const int e0 = six_value_mode ? a : b, e1 = six_value_mode ? b : a;
  std::array<double, 8> palette{};
  for (int c = 0; c < 8; ++c) palette[size_t(c)] = ref::bc4_unorm(bc4_block(e0, e1, {c}).data(), 0, 0);
  std::array<int, 16> codes{};
  for (int i = 0; i < 16; ++i)
    for (int c = 1; c < 8; ++c)
      if (std::fabs(palette[size_t(c)] - v[size_t(i)]) < std::fabs(palette[size_t(codes[size_t(i)])] - v[size_t(i)]))
        codes[size_t(i)] = c;
  return bc4_block(e0, e1, codes);
}
}  // namespace

std::string block_hex(const uint8_t* b) {
  char buf[40];
  for (int i = 0; i < 16; ++i) std::snprintf(buf + 2 * i, 3, "%02x", b[i]);
  return buf;
}

// A 32 x 32 BC5_UNORM normal map (8 x 8 blocks):
//   block rows 0-3: a smooth tangent-space normal field (the normals of a height field of two
//     sine bumps, r = x / 2 + 1 / 2, g = y / 2 + 1 / 2), encoded by encode_bc4 in the eight-
//     and six-value modes alternately (a checkerboard of blocks);
//   block row 4: hand-made extremes: all eight codes of (255, 0) and (0, 255); e0 = e1; the
//     literal 0 and 255 of the six-value mode; the endpoints 48, 167 where lavapipe's decode
//     is 1.6 codes low; adjacent endpoints (1, 0) and (254, 255); texels at the rim of the
//     disk and outside it (r = g = 255: z clamps to 0) and the centre (128, 128);
//   block rows 5-7: random bytes (either endpoint order, any codes).
std::vector<uint8_t> bc5_normal_map(int bw, int bh) {
  std::vector<uint8_t> m(size_t(bw) * size_t(bh) * 16);
  auto put = [&](int bx, int by, const std::array<uint8_t, 8>& r, const std::array<uint8_t, 8>& g) {
    uint8_t* b = &m[(size_t(by) * size_t(bw) + size_t(bx)) * 16];
    std::copy(r.begin(), r.end(), b);
    std::copy(g.begin(), g.end(), b + 8);
  };
  const int w = 4 * bw, h = 4 * bh;
  for (int by = 0; by < 4; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      std::array<double, 16> r{}, g{};
      for (int i = 0; i < 16; ++i) {
        const double u = (4 * bx + i % 4 + 0.5) / w, v = (4 * by + i / 4 + 0.5) / h;
        // h(u, v) = 0.15 sin(2 pi u) sin(2 pi v) + 0.05 cos(6 pi u): n = normalize(-dh/du, -dh/dv, 1)
        const double du = 0.15 * 2 * M_PI * std::cos(2 * M_PI * u) * std::sin(2 * M_PI * v) -
                          0.05 * 6 * M_PI * std::sin(6 * M_PI * u);
        const double dv = 0.15 * 2 * M_PI * std::sin(2 * M_PI * u) * std::cos(2 * M_PI * v);
        const glm::dvec3 n = glm::normalize(glm::dvec3(-du, -dv, 1));
        r[size_t(i)] = n.x * 0.5 + 0.5;
        g[size_t(i)] = n.y * 0.5 + 0.5;
      }
      const bool six = (bx + by) % 2 == 1;
      put(bx, by, encode_bc4(r, six), encode_bc4(g, !six));
    }
  std::array<int, 16> all{}, five{};
  for (int i = 0; i < 16; ++i) all[size_t(i)] = i % 8, five[size_t(i)] = i % 2 ? 5 : 4;
  const std::array<int, 16> centre{};  // code 0 everywhere
  put(0, 4, bc4_block(255, 0, all), bc4_block(0, 255, all));
  put(1, 4, bc4_block(128, 128, all), bc4_block(200, 200, all));
  put(2, 4, bc4_block(48, 167, all), bc4_block(167, 48, all));
  put(3, 4, bc4_block(48, 167, five), bc4_block(48, 167, five));
  put(4, 4, bc4_block(1, 0, all), bc4_block(254, 255, all));
  put(5, 4, bc4_block(255, 255, centre), bc4_block(255, 255, centre));  // outside the disk
  put(6, 4, bc4_block(255, 128, all), bc4_block(128, 0, all));          // the rim and around it
  put(7, 4, bc4_block(128, 128, centre), bc4_block(128, 128, centre));  // the centre: z = 1
  uint32_t s = 2026;
  for (size_t i = size_t(5) * size_t(bw) * 16; i < m.size(); ++i) {
    s = s * 1664525u + 1013904223u;
    m[i] = uint8_t(s >> 24);
  }
  return m;
}

}  // namespace sc::scene
