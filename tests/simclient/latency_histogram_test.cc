#include "simclient/latency_histogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

namespace uavcr::sim {
namespace {

TEST(HistBucketTest, EveryValueLiesInItsBucketAndBucketsAreContiguous) {
  for (uint64_t v : {0ull, 1ull, 127ull, 128ull, 129ull, 255ull, 256ull, 1000ull, 123456789ull,
                     (1ull << 40) - 1}) {
    const int b = HistBucketOf(v);
    EXPECT_LE(HistBucketLower(b), v) << v;
    EXPECT_LT(v, HistBucketUpper(b)) << v;
  }
  for (int b = 0; b + 1 < kHistBuckets; ++b) {
    ASSERT_EQ(HistBucketUpper(b), HistBucketLower(b + 1)) << b;
  }
}

TEST(HistBucketTest, RelativeWidthIsAtMostOneSixtyFourth) {
  for (int b = kHistLinear; b < kHistBuckets; ++b) {
    const double lo = static_cast<double>(HistBucketLower(b));
    const double width = static_cast<double>(HistBucketUpper(b) - HistBucketLower(b));
    ASSERT_LE(width / lo, 1.0 / 64.0 + 1e-12) << b;
  }
}

TEST(LatencyHistogramTest, QuantilesMatchSortedSamplesToBucketPrecision) {
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> dist(std::log(300e3), 0.8);  // ~0.3 ms
  std::vector<uint64_t> samples;
  LatencyHistogram h;
  for (int i = 0; i < 20000; ++i) {
    const uint64_t v = static_cast<uint64_t>(dist(rng));
    samples.push_back(v);
    h.Record(v);
  }
  std::sort(samples.begin(), samples.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const size_t rank = static_cast<size_t>(std::ceil(q * samples.size()));
    const double exact = static_cast<double>(samples[rank - 1]);
    EXPECT_NEAR(h.QuantileNs(q), exact, exact / 100.0) << q;
  }
  EXPECT_EQ(h.QuantileNs(1.0), static_cast<double>(samples.back()));
  EXPECT_EQ(h.max_ns(), samples.back());
  EXPECT_EQ(h.min_ns(), samples.front());
  EXPECT_EQ(h.count(), samples.size());
}

TEST(LatencyHistogramTest, SinceSubtractsAnEarlierSnapshot) {
  LatencyHistogram h;
  for (int i = 0; i < 100; ++i) h.Record(1000);
  const LatencyHistogram before = h;
  for (int i = 0; i < 10; ++i) h.Record(5'000'000);
  const LatencyHistogram d = h.Since(before);
  EXPECT_EQ(d.count(), 10u);
  EXPECT_NEAR(d.QuantileNs(0.5), 5e6, 5e6 / 100);
}

TEST(LatencyHistogramTest, EmptyHistogramHasZeroQuantilesAndSaysSo) {
  LatencyHistogram h;
  EXPECT_EQ(h.QuantileNs(0.99), 0.0);
  EXPECT_EQ(h.Ascii(), "  (no samples)\n");
}

TEST(LatencyHistogramTest, AsciiRowsCountEverySample) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.Record(static_cast<uint64_t>(i) * 1000);
  const std::string text = h.Ascii(10, 20);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 10);
  // The counts in the rows add up to the samples.
  long total = 0;
  size_t pos = 0;
  while ((pos = text.find("| ", pos)) != std::string::npos) {
    total += std::strtol(text.c_str() + pos + 2, nullptr, 10);
    pos += 2;
  }
  EXPECT_EQ(total, 1000);
}

TEST(ConcurrentLatencyHistogramTest, RecordsFromManyThreadsAreAllCounted) {
  ConcurrentLatencyHistogram c;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&c, t] {
      for (int i = 0; i < 10000; ++i) c.Record(static_cast<uint64_t>(1000 * (t + 1) + i));
    });
  }
  for (auto& th : threads) th.join();
  const LatencyHistogram h = c.Snapshot();
  EXPECT_EQ(h.count(), 40000u);
  EXPECT_EQ(h.min_ns(), 1000u);
  EXPECT_EQ(h.max_ns(), 4000u + 9999u);
}

}  // namespace
}  // namespace uavcr::sim
