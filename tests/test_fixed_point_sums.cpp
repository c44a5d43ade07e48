// fixed_point_column_sums: the same bits on any number of threads, and the sums to within the
// fixed point's resolution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "util/fixed_point_sums.h"

namespace radiosity {
namespace {

struct Share {
  size_t column;
  double value;
};

// Rows of 0 to 200 shares each, most to a few columns (as an emitter's nodes take most links),
// of values over nine decades.
std::vector<std::vector<Share>> random_rows(size_t rows, size_t columns, unsigned seed) {
  std::mt19937_64 random(seed);
  std::uniform_int_distribution<int> count(0, 200);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<Share>> out(rows);
  for (std::vector<Share>& row : out) {
    const int n = count(random);
    for (int k = 0; k < n; ++k) {
      const size_t column = unit(random) < 0.3 ? random() % 4 : random() % columns;
      row.push_back({column, std::pow(10.0, -9.0 * unit(random))});
    }
  }
  return out;
}

std::vector<double> sums_on(const std::vector<std::vector<Share>>& rows, size_t columns,
                            int threads) {
  return fixed_point_column_sums(rows.size(), columns, threads, [&](size_t row, auto& add) {
    for (const Share& share : rows[row]) add(share.column, share.value);
  });
}

TEST(FixedPointSums, SameBitsOnAnyNumberOfThreads) {
  constexpr size_t kColumns = 3000;
  const std::vector<std::vector<Share>> rows = random_rows(5000, kColumns, 11);
  const std::vector<double> one = sums_on(rows, kColumns, 1);
  for (int threads : {2, 3, 7, 16, 40}) {
    const std::vector<double> many = sums_on(rows, kColumns, threads);
    ASSERT_EQ(many.size(), kColumns);
    for (size_t c = 0; c < kColumns; ++c) {
      ASSERT_EQ(std::memcmp(&many[c], &one[c], sizeof(double)), 0)
          << "column " << c << " on " << threads << " threads";
    }
  }
}

TEST(FixedPointSums, SumsToWithinHalfAUnitPerShare) {
  constexpr size_t kColumns = 500;
  const std::vector<std::vector<Share>> rows = random_rows(2000, kColumns, 12);
  std::vector<double> exact(kColumns, -1.0);  // poison: a column with no share must come out 0
  std::vector<double> shares(kColumns, 0.0);
  for (const std::vector<Share>& row : rows) {
    for (const Share& share : row) {
      exact[share.column] = std::max(exact[share.column], 0.0) + share.value;
      shares[share.column] += 1.0;
    }
  }
  const std::vector<double> sums = sums_on(rows, kColumns + 7, 4);
  ASSERT_EQ(sums.size(), kColumns + 7);
  int checked = 0;
  for (size_t c = 0; c < kColumns; ++c) {
    if (shares[c] == 0.0) continue;
    ++checked;
    EXPECT_NEAR(sums[c], exact[c], (0.5 * shares[c] + 1.0) / kSumFixedPoint + 1e-15 * exact[c])
        << "column " << c;
  }
  EXPECT_GT(checked, static_cast<int>(kColumns / 2));
  for (size_t c = kColumns; c < kColumns + 7; ++c) EXPECT_EQ(sums[c], 0.0) << "column " << c;
}

TEST(FixedPointSums, ClampsSharesToTheirRange) {
  const std::vector<std::vector<Share>> rows = {
      {{0, -3.0}, {1, 1e30}, {1, 1e30}, {2, 0.25}}};
  const std::vector<double> sums = sums_on(rows, 3, 2);
  EXPECT_EQ(sums[0], 0.0) << "a negative share counts as none";
  EXPECT_EQ(sums[1], 2 * kMaxFixedPointShare) << "each share at most the largest";
  EXPECT_EQ(sums[2], 0.25);
}

TEST(FixedPointSums, NoRows) {
  const std::vector<double> sums =
      fixed_point_column_sums(0, 5, 4, [](size_t, auto&) { FAIL() << "no row to add"; });
  EXPECT_EQ(sums, std::vector<double>(5, 0.0));
}

}  // namespace
}  // namespace radiosity
