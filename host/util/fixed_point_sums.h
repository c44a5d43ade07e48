// Sums of many shares into columns, in parallel and in the same bits on any number of threads:
// each thread adds the shares of the rows it claims as integers in fixed point into sums of its
// own, and integers add up to the same sum in any order (as the device's column sums do with
// integer atomics).
#pragma once

#include <algorithm>
#include <atomic>
#include <vector>

#include "util/parallel_for.h"

namespace radiosity {

// 2^40: shares resolved to 1e-12, sums up to 8e6 before the 64 bits run out.
constexpr double kSumFixedPoint = 1099511627776.0;
// A share is clamped to [0, 2^10], so that it takes 8,192 shares at the clamp to overflow a sum
// (a column sum is about its sender's scene form factor, a few at most).
constexpr double kMaxFixedPointShare = 1024.0;
// Partial sums (one per column each) that the threads add to, at most.
constexpr int kMaxPartialSums = 16;
// Rows a thread claims at a time.
constexpr size_t kSumRowChunk = 64;

// Per column, the sum of the non-negative shares that `shares_of_row(row, add)` adds for every
// row in [0, rows), each through add(column, share).
template <typename SharesOfRow>
std::vector<double> fixed_point_column_sums(size_t rows, size_t columns, int threads,
                                            const SharesOfRow& shares_of_row) {
  const size_t partials = std::min<size_t>(thread_count(threads), kMaxPartialSums);
  std::vector<std::vector<long long>> partial(partials);
  // Rows go to whichever thread claims them: the sums do not depend on which.
  std::atomic<size_t> next_row{0};
  parallel_for(partials, threads, 1, [&](size_t begin, size_t end) {
    for (size_t p = begin; p < end; ++p) {
      std::vector<long long>& sums = partial[p];
      sums.assign(columns, 0);
      const auto add = [&sums](size_t column, double share) {
        sums[column] += static_cast<long long>(
            std::clamp(share, 0.0, kMaxFixedPointShare) * kSumFixedPoint + 0.5);
      };
      for (size_t first; (first = next_row.fetch_add(kSumRowChunk)) < rows;) {
        for (size_t row = first; row < std::min(first + kSumRowChunk, rows); ++row) {
          shares_of_row(row, add);
        }
      }
    }
  });
  std::vector<double> total(columns);
  parallel_for(columns, threads, 4096, [&](size_t begin, size_t end) {
    for (size_t c = begin; c < end; ++c) {
      long long sum = 0;
      for (const std::vector<long long>& sums : partial) sum += sums[c];
      total[c] = static_cast<double>(sum) / kSumFixedPoint;
    }
  });
  return total;
}

}  // namespace radiosity
