// Latency histograms for the load test: log-linear buckets (HdrHistogram's layout with 64
// sub-buckets per power of two), so any recorded value is known to within 1/128 of itself
// (about 0.8%) from 1 ns to about 36 minutes in a fixed array of 2304 buckets.
//
//   LatencyHistogram           plain counts; percentiles, merging, difference, ASCII plot.
//   ConcurrentLatencyHistogram lock-free recording from many threads (relaxed atomics);
//                              Snapshot() gives a LatencyHistogram.
#ifndef UAVCR_SIMCLIENT_LATENCY_HISTOGRAM_H_
#define UAVCR_SIMCLIENT_LATENCY_HISTOGRAM_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

namespace uavcr::sim {

inline constexpr int kHistSubBits = 6;                 // 64 sub-buckets per octave
inline constexpr int kHistLinear = 2 << kHistSubBits;  // values below 128 ns exact
inline constexpr int kHistOctaves = 34;                // up to 2^40 ns
inline constexpr int kHistBuckets = kHistLinear + kHistOctaves * (1 << kHistSubBits);

// Bucket of a value in nanoseconds (values beyond the range go to the last bucket), and the
// bucket's [lower, upper) bounds.
int HistBucketOf(uint64_t value_ns);
uint64_t HistBucketLower(int bucket);
uint64_t HistBucketUpper(int bucket);

class LatencyHistogram {
 public:
  void Record(uint64_t value_ns, uint64_t count = 1);
  void Merge(const LatencyHistogram& other);
  // This minus an earlier snapshot of the same recorder (counts only; min/max are this one's).
  LatencyHistogram Since(const LatencyHistogram& earlier) const;

  uint64_t count() const { return count_; }
  uint64_t max_ns() const { return max_ns_; }
  uint64_t min_ns() const { return count_ == 0 ? 0 : min_ns_; }
  double mean_ns() const { return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_) / count_; }
  uint64_t bucket(int i) const { return buckets_[i]; }

  // The q-quantile (q in [0, 1]): the smallest recorded value v such that at least
  // ceil(q * count) values are <= v, as its bucket's midpoint clamped to [min, max]. 0 when
  // empty. The first and last ranks give min and max exactly.
  double QuantileNs(double q) const;
  double QuantileMs(double q) const { return QuantileNs(q) * 1e-6; }

  // Rows of a horizontal bar chart, `rows` log-spaced bins from min to max:
  // "   0.210 -    0.262 ms |#####################           |   1234  12.3%".
  std::string Ascii(int rows = 20, int bar_width = 40) const;

 private:
  friend class ConcurrentLatencyHistogram;
  std::array<uint64_t, kHistBuckets> buckets_{};
  uint64_t count_ = 0;
  uint64_t sum_ns_ = 0;
  uint64_t min_ns_ = UINT64_MAX;
  uint64_t max_ns_ = 0;
};

class ConcurrentLatencyHistogram {
 public:
  void Record(uint64_t value_ns);
  // Consistent enough for progress lines: each counter is read atomically, not all at once.
  LatencyHistogram Snapshot() const;

 private:
  std::array<std::atomic<uint64_t>, kHistBuckets> buckets_{};
  std::atomic<uint64_t> count_{0};
  std::atomic<uint64_t> sum_ns_{0};
  std::atomic<uint64_t> min_ns_{UINT64_MAX};
  std::atomic<uint64_t> max_ns_{0};
};

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_LATENCY_HISTOGRAM_H_
