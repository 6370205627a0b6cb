// The particle filters' random numbers: xorshift64* with Box-Muller normals.
// Deterministic for a seed, no state beyond this struct, no allocation, and
// fast enough that drawing 50 particles costs nothing beside weighing them.
#pragma once

#include <cmath>
#include <cstdint>

namespace rapport::perception {

struct ParticleRng {
  std::uint64_t s = 1;  // never 0 (xorshift's fixed point): seed with seed | 1
  bool has_spare = false;
  float spare = 0.f;

  // A seed spread through splitmix64, so nearby seeds start far apart.
  void seed(std::uint64_t seed) noexcept {
    std::uint64_t z = seed + 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    s = (z ^ (z >> 31)) | 1u;
    has_spare = false;
  }
  std::uint64_t next() noexcept {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ull;
  }
  float uniform() noexcept { return static_cast<float>(next() >> 40) * (1.f / 16777216.f); }  // [0, 1), 24 bits
  float gaussian() noexcept {
    if (has_spare) {
      has_spare = false;
      return spare;
    }
    const float u1 = static_cast<float>((next() >> 40) + 1) * (1.f / 16777216.f);  // (0, 1]: finite log
    const float a = 6.2831853f * uniform();
    const float r = std::sqrt(-2.f * std::log(u1));
    spare = r * std::sin(a);
    has_spare = true;
    return r * std::cos(a);
  }
};

}  // namespace rapport::perception
