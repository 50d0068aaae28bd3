// The seeded generator: reproducible, independent streams, and correct distributions (tolerances
// are multiples of the standard error of each statistic).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "s2g/core/rng.h"

namespace s2g::core {
namespace {

std::vector<std::uint64_t> Draw(Rng rng, int n) {
  std::vector<std::uint64_t> v(static_cast<std::size_t>(n));
  for (auto& x : v) x = rng.NextU64();
  return v;
}

TEST(core_Rng, SameSeedAndStreamGiveTheSameSequence) {
  EXPECT_EQ(Draw(Rng(42, 3), 1000), Draw(Rng(42, 3), 1000));
  Rng a(7), b(7);
  for (int i = 0; i < 1001; ++i) {  // odd count: the polar method's spare value is part of the state
    ASSERT_EQ(a.Normal(), b.Normal()) << i;
    ASSERT_EQ(a.Uniform(), b.Uniform()) << i;
    ASSERT_EQ(a.UniformInt(13), b.UniformInt(13)) << i;
  }
  // A copy continues the same sequence.
  Rng c = a;
  EXPECT_EQ(Draw(a, 10), Draw(c, 10));
}

TEST(core_Rng, DifferentStreamsAndSeedsDiffer) {
  std::set<std::uint64_t> firsts;
  for (std::uint64_t stream = 0; stream < 200; ++stream) firsts.insert(Rng(1, stream).NextU64());
  for (std::uint64_t seed = 0; seed < 200; ++seed) firsts.insert(Rng(seed + 1000, 0).NextU64());
  EXPECT_EQ(firsts.size(), 400u);
  // Seeds 0 and 1, streams 0 and 1: no shared values in the first 1000 draws.
  const auto s00 = Draw(Rng(0, 0), 1000), s01 = Draw(Rng(0, 1), 1000), s10 = Draw(Rng(1, 0), 1000);
  std::set<std::uint64_t> all(s00.begin(), s00.end());
  all.insert(s01.begin(), s01.end());
  all.insert(s10.begin(), s10.end());
  EXPECT_EQ(all.size(), 3000u);
  // Neighbouring streams are uncorrelated: |r| within 4 standard errors (1/sqrt(n)).
  const int n = 20000;
  Rng a(99, 0), b(99, 1);
  double sa = 0, sb = 0, sab = 0, saa = 0, sbb = 0;
  for (int i = 0; i < n; ++i) {
    const double x = a.Uniform(), y = b.Uniform();
    sa += x; sb += y; sab += x * y; saa += x * x; sbb += y * y;
  }
  const double cov = sab / n - sa / n * sb / n;
  const double r = cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
  EXPECT_LT(std::abs(r), 4.0 / std::sqrt(n)) << r;
}

TEST(core_Rng, UniformIsInRangeWithMeanAndVarianceOfU01) {
  Rng rng(11);
  const int n = 100000;
  double sum = 0, sum2 = 0, lo = 1, hi = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  const double var = sum2 / n - (sum / n) * (sum / n);
  EXPECT_NEAR(var, 1.0 / 12, 4 * std::sqrt(1.0 / 180 / n));  // Var(U^2)-based standard error
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1 - 1e-3);
  for (int i = 0; i < 1000; ++i) {
    const double x = rng.Uniform(-2.0, 3.0);
    ASSERT_GE(x, -2.0);
    ASSERT_LT(x, 3.0);
  }
}

TEST(core_Rng, NormalHasMeanZeroAndUnitSd) {
  Rng rng(2024);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  int within1 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    within1 += std::abs(x) < 1.0;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));           // se of the mean: 1/sqrt(n)
  EXPECT_NEAR(var, 1.0, 4.0 * std::sqrt(2.0 / n));      // se of the variance: sqrt(2/n)
  EXPECT_NEAR(sum4 / n, 3.0, 4.0 * std::sqrt(96.0 / n));  // 4th moment 3, Var(x^4) = 105 - 9
  const double p1 = 0.682689492137;                       // P(|x| < 1)
  EXPECT_NEAR(within1 / static_cast<double>(n), p1, 4 * std::sqrt(p1 * (1 - p1) / n));
  Rng r2(5);
  double s = 0;
  for (int i = 0; i < 10000; ++i) s += r2.Normal(10.0, 0.5);
  EXPECT_NEAR(s / 10000, 10.0, 4 * 0.5 / 100);
}

TEST(core_Rng, UniformIntIsInRangeAndUnbiased) {
  Rng rng(31);
  const int k = 7, n = 70000;
  std::vector<int> count(k, 0);
  for (int i = 0; i < n; ++i) {
    const std::uint64_t v = rng.UniformInt(k);
    ASSERT_LT(v, static_cast<std::uint64_t>(k));
    ++count[v];
  }
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / k) * (c - n / k) / static_cast<double>(n / k);
  EXPECT_LT(chi2, 24.3) << "chi-square with 6 degrees of freedom (p = 0.9995)";
  for (int i = 0; i < 100; ++i) EXPECT_EQ(rng.UniformInt(1), 0u);
  // A range of 3 * 2^62: plain modulo of a 64-bit draw would put half the values below 2^62
  // instead of a third.
  const std::uint64_t big = 3ull << 62;
  const int m = 30000;
  int low = 0;
  for (int i = 0; i < m; ++i) {
    const std::uint64_t v = rng.UniformInt(big);
    ASSERT_LT(v, big);
    low += v < (1ull << 62);
  }
  EXPECT_NEAR(low / static_cast<double>(m), 1.0 / 3, 4 * std::sqrt(2.0 / 9 / m));
}

}  // namespace
}  // namespace s2g::core
