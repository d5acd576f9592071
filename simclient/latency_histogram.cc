#include "simclient/latency_histogram.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <vector>

#include "absl/strings/str_format.h"

namespace uavcr::sim {

int HistBucketOf(uint64_t v) {
  if (v < static_cast<uint64_t>(kHistLinear)) return static_cast<int>(v);
  // v has bit_width >= kHistSubBits + 2; keep its top kHistSubBits + 1 bits.
  const int shift = std::bit_width(v) - (kHistSubBits + 1);
  const int octave = shift - 1;
  if (octave >= kHistOctaves) return kHistBuckets - 1;
  const int top = static_cast<int>(v >> shift);  // in [64, 128)
  return kHistLinear + octave * (1 << kHistSubBits) + (top - (1 << kHistSubBits));
}

uint64_t HistBucketLower(int bucket) {
  if (bucket < kHistLinear) return static_cast<uint64_t>(bucket);
  const int k = bucket - kHistLinear;
  const int shift = k / (1 << kHistSubBits) + 1;
  const uint64_t top = static_cast<uint64_t>(k % (1 << kHistSubBits) + (1 << kHistSubBits));
  return top << shift;
}

uint64_t HistBucketUpper(int bucket) {
  if (bucket < kHistLinear) return static_cast<uint64_t>(bucket) + 1;
  const int k = bucket - kHistLinear;
  const int shift = k / (1 << kHistSubBits) + 1;
  const uint64_t top = static_cast<uint64_t>(k % (1 << kHistSubBits) + (1 << kHistSubBits));
  return (top + 1) << shift;
}

void LatencyHistogram::Record(uint64_t value_ns, uint64_t count) {
  if (count == 0) return;
  buckets_[HistBucketOf(value_ns)] += count;
  count_ += count;
  sum_ns_ += value_ns * count;
  min_ns_ = std::min(min_ns_, value_ns);
  max_ns_ = std::max(max_ns_, value_ns);
}

void LatencyHistogram::Merge(const LatencyHistogram& other) {
  for (int i = 0; i < kHistBuckets; ++i) buckets_[i] += other.buckets_[i];
  count_ += other.count_;
  sum_ns_ += other.sum_ns_;
  min_ns_ = std::min(min_ns_, other.min_ns_);
  max_ns_ = std::max(max_ns_, other.max_ns_);
}

LatencyHistogram LatencyHistogram::Since(const LatencyHistogram& earlier) const {
  LatencyHistogram d;
  d.count_ = 0;
  for (int i = 0; i < kHistBuckets; ++i) {
    d.buckets_[i] = buckets_[i] >= earlier.buckets_[i] ? buckets_[i] - earlier.buckets_[i] : 0;
    d.count_ += d.buckets_[i];
  }
  d.sum_ns_ = sum_ns_ >= earlier.sum_ns_ ? sum_ns_ - earlier.sum_ns_ : 0;
  // Bounds of the difference: from its lowest and highest non-empty buckets.
  int lo = 0, hi = kHistBuckets - 1;
  while (lo < kHistBuckets && d.buckets_[lo] == 0) ++lo;
  while (hi >= 0 && d.buckets_[hi] == 0) --hi;
  if (lo <= hi) {
    d.min_ns_ = std::max(HistBucketLower(lo), min_ns_);
    d.max_ns_ = std::min(HistBucketUpper(hi) - 1, max_ns_);
  }
  return d;
}

double LatencyHistogram::QuantileNs(double q) const {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  const uint64_t rank =
      std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(q * static_cast<double>(count_))));
  // The extremes are known exactly.
  if (rank >= count_) return static_cast<double>(max_ns_);
  if (rank == 1) return static_cast<double>(min_ns());
  uint64_t cum = 0;
  for (int i = 0; i < kHistBuckets; ++i) {
    cum += buckets_[i];
    if (cum >= rank) {
      const double mid = 0.5 * (static_cast<double>(HistBucketLower(i)) +
                                static_cast<double>(HistBucketUpper(i) - 1));
      return std::clamp(mid, static_cast<double>(min_ns()), static_cast<double>(max_ns_));
    }
  }
  return static_cast<double>(max_ns_);
}

std::string LatencyHistogram::Ascii(int rows, int bar_width) const {
  if (count_ == 0) return "  (no samples)\n";
  const double lo = std::max(1.0, static_cast<double>(min_ns()));
  const double hi = std::max(lo * 1.0001, static_cast<double>(max_ns_) + 1.0);
  rows = std::max(1, rows);
  // Log-spaced edges; each fine bucket goes to the row holding its midpoint.
  std::vector<double> edges(rows + 1);
  for (int r = 0; r <= rows; ++r) edges[r] = lo * std::pow(hi / lo, static_cast<double>(r) / rows);
  std::vector<uint64_t> counts(rows, 0);
  for (int i = 0; i < kHistBuckets; ++i) {
    if (buckets_[i] == 0) continue;
    const double mid = std::clamp(
        0.5 * (static_cast<double>(HistBucketLower(i)) + static_cast<double>(HistBucketUpper(i))),
        lo, hi);
    int r = static_cast<int>(std::floor(std::log(mid / lo) / std::log(hi / lo) * rows));
    counts[std::clamp(r, 0, rows - 1)] += buckets_[i];
  }
  const uint64_t peak = *std::max_element(counts.begin(), counts.end());
  std::string out;
  for (int r = 0; r < rows; ++r) {
    const int len = peak == 0
                        ? 0
                        : static_cast<int>(std::lround(static_cast<double>(counts[r]) /
                                                       static_cast<double>(peak) * bar_width));
    out += absl::StrFormat("  %9.3f - %9.3f ms |%-*s| %9d %5.1f%%\n", edges[r] * 1e-6,
                           edges[r + 1] * 1e-6, bar_width, std::string(len, '#'), counts[r],
                           100.0 * static_cast<double>(counts[r]) / static_cast<double>(count_));
  }
  return out;
}

void ConcurrentLatencyHistogram::Record(uint64_t value_ns) {
  buckets_[HistBucketOf(value_ns)].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  sum_ns_.fetch_add(value_ns, std::memory_order_relaxed);
  uint64_t m = max_ns_.load(std::memory_order_relaxed);
  while (value_ns > m && !max_ns_.compare_exchange_weak(m, value_ns, std::memory_order_relaxed)) {
  }
  m = min_ns_.load(std::memory_order_relaxed);
  while (value_ns < m && !min_ns_.compare_exchange_weak(m, value_ns, std::memory_order_relaxed)) {
  }
}

LatencyHistogram ConcurrentLatencyHistogram::Snapshot() const {
  LatencyHistogram h;
  h.count_ = 0;
  for (int i = 0; i < kHistBuckets; ++i) {
    h.buckets_[i] = buckets_[i].load(std::memory_order_relaxed);
    h.count_ += h.buckets_[i];
  }
  h.sum_ns_ = sum_ns_.load(std::memory_order_relaxed);
  h.min_ns_ = min_ns_.load(std::memory_order_relaxed);
  h.max_ns_ = max_ns_.load(std::memory_order_relaxed);
  return h;
}

}  // namespace uavcr::sim
