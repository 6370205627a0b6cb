// The per-frame kernels: features of a row and the classify-and-adapt loop,
// in OpenCV's universal intrinsics (SSE2 on x86-64, NEON on ARM; 128-bit, the
// width every build target has). GCC does not vectorise the loop by itself:
// it has too many selects, and a scalar version with branches mispredicts on
// every edge and hole (it was slower; bench_background times this one).
#include <algorithm>
#include <cstring>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>

#include "rapport/perception/background/background.hpp"

namespace rapport::perception {

void BackgroundModel::row_features(const std::uint8_t* px) noexcept {
  float* __restrict S = row_s_.data();
  float* __restrict R = row_r_.data();
  float* __restrict G = row_g_.data();
  const int w = size_.width;
  int x = 0;
  const cv::v_float32x4 one = cv::v_setall_f32(1.f), third = cv::v_setall_f32(1.f / 3.f);
  const cv::v_float32x4 zero = cv::v_setzero_f32();
  for (; x + 16 <= w; x += 16) {
    cv::v_uint8x16 b, g, r;
    cv::v_load_deinterleave(px + 3 * x, b, g, r);
    cv::v_uint16x8 b0, b1, g0, g1, r0, r1;
    cv::v_expand(b, b0, b1);
    cv::v_expand(g, g0, g1);
    cv::v_expand(r, r0, r1);
    const cv::v_uint16x8 s16[2] = {b0 + g0 + r0, b1 + g1 + r1};
    const cv::v_uint16x8 g16[2] = {g0, g1}, r16[2] = {r0, r1};
    for (int h = 0; h < 2; ++h) {
      cv::v_uint32x4 s32[2], g32[2], r32[2];
      cv::v_expand(s16[h], s32[0], s32[1]);
      cv::v_expand(g16[h], g32[0], g32[1]);
      cv::v_expand(r16[h], r32[0], r32[1]);
      for (int q = 0; q < 2; ++q) {
        const int o = x + 8 * h + 4 * q;
        const cv::v_float32x4 s = cv::v_cvt_f32(cv::v_reinterpret_as_s32(s32[q]));
        const cv::v_float32x4 inv = one / cv::v_max(s, one);
        const cv::v_float32x4 lit = s > zero;  // a black pixel has no chromaticity: grey
        cv::v_store(S + o, s);
        cv::v_store(R + o, cv::v_select(lit, cv::v_cvt_f32(cv::v_reinterpret_as_s32(r32[q])) * inv, third));
        cv::v_store(G + o, cv::v_select(lit, cv::v_cvt_f32(cv::v_reinterpret_as_s32(g32[q])) * inv, third));
      }
    }
  }
  for (; x < w; ++x) {
    const float b = px[3 * x], g = px[3 * x + 1], r = px[3 * x + 2];
    const float s = b + g + r;
    const float inv = 1.f / std::max(s, 1.f);
    S[x] = s;
    R[x] = s > 0.f ? r * inv : 1.f / 3.f;
    G[x] = s > 0.f ? g * inv : 1.f / 3.f;
  }
}

void BackgroundModel::classify(const cv::Mat& bgr, const cv::Mat& depth) noexcept {
  using V = cv::v_float32x4;
  const BackgroundConfig& c = config_;
  const float gain = static_cast<float>(gain_), inv_gain = 1.f / gain;
  // Squared thresholds: no sqrt in the loop. Intensity spreads are learnt in
  // gain-normalised units and scale with the gain; chromaticity noise goes as
  // 1/intensity, so its learnt variance scales with 1/gain^2.
  const V vgain = cv::v_setall_f32(gain), vinv_gain = cv::v_setall_f32(inv_gain);
  const V ks2 = cv::v_setall_f32(c.luma_sigmas * c.luma_sigmas * gain * gain);
  const V s_floor = cv::v_setall_f32(3.f * c.luma_floor), rel = cv::v_setall_f32(c.luma_relative);
  const V kc2 = cv::v_setall_f32(c.chroma_sigmas * c.chroma_sigmas * inv_gain * inv_gain);
  const V c_floor2 = cv::v_setall_f32(c.chroma_floor * c.chroma_floor);
  const V dark = cv::v_setall_f32(3.f * c.dark_intensity);
  const V strong2 = cv::v_setall_f32(c.depth_match_colour_factor * c.depth_match_colour_factor);
  const V same2 = cv::v_setall_f32(c.nearer_colour_same * c.nearer_colour_same);
  const V same_on = same2 > cv::v_setzero_f32();  // 0 disables the overhang test
  const V kd2 = cv::v_setall_f32(c.depth_sigmas * c.depth_sigmas), per_m2 = cv::v_setall_f32(c.depth_sigma_per_m2);
  const V floor_z2 = cv::v_setall_f32(c.depth_floor_m * c.depth_floor_m);
  const V near = cv::v_setall_f32(c.unknown_background_near_m), min_valid = cv::v_setall_f32(c.min_depth_validity);
  const V a = cv::v_setall_f32(c.adapt_rate), zero = cv::v_setzero_f32(), one = cv::v_setall_f32(1.f);
  const V inf = cv::v_setall_f32(std::numeric_limits<float>::infinity());
  const V mature = cv::v_setall_f32(mature_age_), colour_age = cv::v_setall_f32(static_cast<float>(c.colour_frames));
  // heal_frames 0: a count that is never reached.
  const V heal_at = cv::v_setall_f32(c.heal_frames > 0 ? static_cast<float>(c.heal_frames) : 1e30f);
  const cv::v_uint32x4 lane_one = cv::v_setall_u32(1);
  int healed = 0;

  const int w = size_.width;
  const float* S = row_s_.data();
  const float* R = row_r_.data();
  const float* G = row_g_.data();
  const float* Z = row_z_.data();
  for (int y = 0; y < size_.height; ++y) {
    row_features(bgr.ptr<std::uint8_t>(y));
    // Rows are padded to a multiple of 8 (the padding reads as black and
    // unmatched); no depth at all reads as unmatched everywhere.
    const std::size_t zbytes = sizeof(float) * static_cast<std::size_t>(w);
    if (depth.empty()) std::memset(row_z_.data(), 0, zbytes);
    else std::memcpy(row_z_.data(), depth.ptr<float>(y), zbytes);
    const std::size_t o = static_cast<std::size_t>(y) * stride_;
    float* ms = model_.s.data() + o;
    float* vs = model_.var_s.data() + o;
    float* mr = model_.r.data() + o;
    float* mg = model_.g.data() + o;
    float* vc = model_.var_c.data() + o;
    float* mz = model_.z.data() + o;
    float* vz = model_.var_z.data() + o;
    float* dv = model_.depth_valid.data() + o;
    float* ag = model_.age.data() + o;
    float* fa = model_.farther.data() + o;

    // Four pixels; returns the foreground lanes (all ones) after adapting.
    const auto step = [&](int x) noexcept {
      // Colour: squared deviations against squared tolerances.
      const V s = cv::v_load(S + x), m_s = cv::v_load(ms + x), v_s = cv::v_load(vs + x);
      const V expected = vgain * m_s;
      const V ds = s - expected;
      const V lum_tol = s_floor + rel * expected;
      const V lum_d2 = ds * ds, lum_t2 = cv::v_max(ks2 * v_s, lum_tol * lum_tol);
      const V chroma_ok = cv::v_min(s, expected) >= dark;
      const V m_r = cv::v_load(mr + x), m_g = cv::v_load(mg + x), v_c = cv::v_load(vc + x);
      const V dr = cv::v_load(R + x) - m_r, dg = cv::v_load(G + x) - m_g;
      const V chr = dr * dr + dg * dg;
      const V chr_d2 = chr & chroma_ok;
      const V chr_t2 = cv::v_max(kc2 * v_c, c_floor2);
      // A colour seeded only a few frames ago is no evidence yet.
      // Negative ages count a forgotten pixel's hold down (forget()).
      const V age_raw = cv::v_load(ag + x);
      const V forgotten = age_raw < zero;
      const V age = cv::v_max(age_raw, zero);
      const V trusted = age >= colour_age;
      const V colour_fg = trusted & ((lum_d2 > lum_t2) | (chr_d2 > chr_t2));
      const V colour_strong = trusted & ((lum_d2 > strong2 * lum_t2) | (chr_d2 > strong2 * chr_t2));
      const V colour_same = same_on & (lum_d2 <= same2 * lum_t2) & (chr_d2 <= same2 * chr_t2);

      // Depth first, where both sides know it. NaN compares false: not valid.
      const V z = cv::v_load(Z + x), bz = cv::v_load(mz + x), v_z = cv::v_load(vz + x), d_v = cv::v_load(dv + x);
      const V valid = (z > zero) & (z < inf);
      const V has_ref = bz > zero;
      const V stereo = per_m2 * bz * bz;
      const V tol2 = kd2 * cv::v_max(cv::v_max(v_z, stereo * stereo), floor_z2);
      const V dz = z - bz, dz2 = dz * dz;
      const V nearer = (dz < zero) & (dz2 > tol2);
      const V matched = dz2 <= tol2;
      // Nearer: foreground (unless its colour is the background's own, the
      // stereo window's overhang, when enabled). Not nearer than a reliable
      // depth: background unless the colour is far off (a sheet of paper on
      // a wall, a far outlier). A weak depth reference: colour as usual.
      const V fg_ref = cv::v_select(nearer, ~colour_same, cv::v_select(d_v >= min_valid, colour_strong, colour_fg));
      // Harville: no depth was ever seen here (textureless), yet now a valid
      // near one is: something textured has come in front.
      const V fg_noref = (z < near) | colour_fg;
      // Unknown current depth is no evidence either way: colour decides --
      // except on a forgotten person, who is still there until the depth
      // shows the surface behind or the hold runs out.
      V fg = cv::v_select(valid, cv::v_select(has_ref, fg_ref, fg_noref), colour_fg | forgotten);

      // Adapt background pixels only (rate 0 at foreground), in gain-
      // normalised units, at 1/(n+1) while young (a running mean, as in
      // learning), then at adapt_rate. The variances by the exact update of
      // an exponentially weighted variance, (1 - r)(v + r d^2), which starts
      // at 0 for a pixel's first sample. Selects, not rate * dz: dz is NaN
      // where unmatched.
      const V rate = cv::v_max(a, one / (age + one));
      const V ab = cv::v_select(fg, zero, rate);
      const V dsn = s * vinv_gain - m_s;
      const V ac = ab & chroma_ok;
      // The first depth ever seen here is taken as is; a far outlier moves
      // the mean a little but must not inflate the spread.
      const V update_z = valid & ~fg;
      const V z_new = cv::v_select(has_ref, bz + rate * dz, z);
      const V vz_new = cv::v_select(has_ref, cv::v_select(matched, (one - rate) * (v_z + rate * dz2), v_z), zero);

      // Heal: a valid depth farther than the background's, frame after
      // frame, with no valid depth at or in front of it in between.
      const V farther = valid & has_ref & (dz > zero) & (dz2 > tol2);
      const V f_old = cv::v_load(fa + x);
      const V f_new = cv::v_select(farther, f_old + one, cv::v_select(valid, zero, f_old));
      const V heal = f_new >= heal_at;
      const V R_ = cv::v_load(R + x), G_ = cv::v_load(G + x);
      cv::v_store(ms + x, cv::v_select(heal, s * vinv_gain, m_s + ab * dsn));
      cv::v_store(vs + x, cv::v_select(heal, zero, (one - ab) * (v_s + ab * dsn * dsn)));
      cv::v_store(mr + x, cv::v_select(heal, R_, m_r + ac * dr));
      cv::v_store(mg + x, cv::v_select(heal, G_, m_g + ac * dg));
      cv::v_store(vc + x, cv::v_select(heal, zero, (one - ac) * (v_c + ac * chr)));
      cv::v_store(mz + x, cv::v_select(heal, z, cv::v_select(update_z, z_new, bz)));
      cv::v_store(vz + x, cv::v_select(heal, zero, cv::v_select(update_z, vz_new, v_z)));
      cv::v_store(dv + x, cv::v_select(heal, one, d_v + ab * ((one & valid) - d_v)));
      const V aged = cv::v_select(forgotten, cv::v_select(fg, age_raw + one, zero),
                                  cv::v_select(fg, age, cv::v_min(age + one, mature)));
      cv::v_store(ag + x, cv::v_select(heal, zero, aged));
      cv::v_store(fa + x, cv::v_select(heal, zero, f_new));
      healed += static_cast<int>(cv::v_reduce_sum(cv::v_reinterpret_as_u32(heal) & lane_one));
      fg = fg & ~heal;
      return cv::v_reinterpret_as_s32(fg);
    };

    std::uint8_t* out = row_out_.data();
    for (int x = 0; x < w; x += 8) {
      const cv::v_int16x8 m16 = cv::v_pack(step(x), step(x + 4));  // all ones -> -1 -> 0xff
      cv::v_store_low(reinterpret_cast<signed char*>(out + x), cv::v_pack(m16, m16));
    }
    std::memcpy(raw_.ptr<std::uint8_t>(y), out, static_cast<std::size_t>(w));
  }
  healed_ += healed;
}

}  // namespace rapport::perception
