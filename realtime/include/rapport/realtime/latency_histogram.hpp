// A fixed-size latency histogram (no allocation, O(1) record).
//
// Log-linear bins in the style of HdrHistogram: every power-of-two octave
// from 2^10 ns (~1 us) to 2^34 ns (~17 s) is split into 16 linear sub-bins,
// so a bin is at most 1/16 of its value wide and a percentile reported at
// the bin centre is within ~3.2% of the truth. Values below 1024 ns share one
// bin, values from 2^34 ns up share the overflow bin; min and max are exact.
//
// Single-threaded: owned and queried by one thread.
#pragma once

#include <array>
#include <bit>
#include <cstdint>

namespace rapport::realtime {

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 4;
  static constexpr int kSubBins = 1 << kSubBits;  // per octave
  static constexpr int kMinExp = 10;              // 1024 ns
  static constexpr int kMaxExp = 34;              // exclusive: 2^34 ns ~ 17.2 s
  static constexpr int kBins = 1 + (kMaxExp - kMinExp) * kSubBins + 1;

  void record(std::int64_t ns) noexcept {
    if (ns < 0) ns = 0;
    ++bins_[static_cast<std::size_t>(bin_of(ns))];
    ++count_;
    sum_ += ns;
    if (ns > max_) max_ = ns;
    if (count_ == 1 || ns < min_) min_ = ns;
  }

  void reset() noexcept { *this = LatencyHistogram{}; }

  void merge(const LatencyHistogram& o) noexcept {
    if (o.count_ == 0) return;
    for (std::size_t i = 0; i < bins_.size(); ++i) bins_[i] += o.bins_[i];
    min_ = count_ == 0 ? o.min_ : (o.min_ < min_ ? o.min_ : min_);
    max_ = o.max_ > max_ ? o.max_ : max_;
    count_ += o.count_;
    sum_ += o.sum_;
  }

  std::uint64_t count() const noexcept { return count_; }
  std::int64_t max_ns() const noexcept { return max_; }
  std::int64_t min_ns() const noexcept { return count_ ? min_ : 0; }
  double mean_ns() const noexcept { return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0.0; }

  // q in [0, 1]; 0 when empty. The value of rank ceil(q * count), reported at
  // its bin's centre and clamped to the exact [min, max].
  std::int64_t percentile_ns(double q) const noexcept {
    if (count_ == 0) return 0;
    if (q <= 0.0) return min_;
    if (q >= 1.0) return max_;
    auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_));
    if (static_cast<double>(rank) < q * static_cast<double>(count_)) ++rank;  // ceil
    if (rank == 0) rank = 1;
    std::uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[static_cast<std::size_t>(b)];
      if (seen >= rank) {
        const std::int64_t lo = bin_lower(b);
        const std::int64_t hi = b == kBins - 1 ? max_ : bin_lower(b + 1);
        std::int64_t v = lo + (hi - lo) / 2;
        if (v < min_) v = min_;
        if (v > max_) v = max_;
        return v;
      }
    }
    return max_;
  }
  std::int64_t p50_ns() const noexcept { return percentile_ns(0.50); }
  std::int64_t p99_ns() const noexcept { return percentile_ns(0.99); }

  static constexpr int bin_of(std::int64_t ns) noexcept {
    const auto v = static_cast<std::uint64_t>(ns);
    if (v < (std::uint64_t{1} << kMinExp)) return 0;
    const int e = 63 - std::countl_zero(v);  // floor(log2 v)
    if (e >= kMaxExp) return kBins - 1;
    const int sub = static_cast<int>((v >> (e - kSubBits)) & (kSubBins - 1));
    return 1 + (e - kMinExp) * kSubBins + sub;
  }

  // Smallest value that falls in bin b (b in [0, kBins)).
  static constexpr std::int64_t bin_lower(int b) noexcept {
    if (b <= 0) return 0;
    if (b >= kBins - 1) return std::int64_t{1} << kMaxExp;
    const int e = kMinExp + (b - 1) / kSubBins;
    const int sub = (b - 1) % kSubBins;
    return (std::int64_t{1} << e) + (static_cast<std::int64_t>(sub) << (e - kSubBits));
  }

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t sum_ = 0;
  std::int64_t min_ = 0;
  std::int64_t max_ = 0;
};

}  // namespace rapport::realtime
