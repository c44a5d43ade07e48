// Device arrays that grow together: each keeps what it is asked to keep, an array that still
// has room does not move, and the buffers replaced are held until released.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "cl/runtime.h"
#include "opencl_test_support.h"
#include "solve/opencl/device_array.h"

namespace radiosity {
namespace {

using namespace test_support;

// `count` distinct values for array `which`, so that a mix-up between arrays shows.
std::vector<cl_uint> values_of(int which, size_t count) {
  std::vector<cl_uint> values(count);
  for (size_t i = 0; i < count; ++i) values[i] = static_cast<cl_uint>(1000003 * which + 7 * i + 1);
  return values;
}

DeviceMemoryBudget roomy_budget() {
  DeviceMemoryBudget budget;
  budget.limit = size_t(1) << 30;
  budget.refuse = [](size_t, const std::string& what) { throw std::runtime_error(what); };
  return budget;
}

void fill_with(ClRuntime& runtime, DeviceArray<cl_uint>& array,
               const std::vector<cl_uint>& values) {
  CL_CHECK(runtime.queue().enqueueWriteBuffer(array.buffer(), CL_TRUE, 0,
                                              values.size() * sizeof(cl_uint), values.data()));
}

class DeviceArrays : public OpenClTest {};

TEST_F(DeviceArrays, GrowTogetherKeepingWhatEachKeeps) {
  ClRuntime& runtime = shared_runtime();
  DeviceMemoryBudget budget = roomy_budget();
  DeviceArray<cl_uint> a("a", budget), b("b", budget), c("c", budget), unmoved("unmoved", budget);
  ASSERT_TRUE(reserve_together(runtime, {{&a, 100, 0}, {&b, 37, 0}, {&c, 5, 0}}));
  ASSERT_TRUE(unmoved.reserve(runtime, 3000, 0));
  fill_with(runtime, a, values_of(1, 100));
  fill_with(runtime, b, values_of(2, 37));
  fill_with(runtime, c, values_of(3, 5));
  fill_with(runtime, unmoved, values_of(4, 3000));
  const cl_mem unmoved_buffer = unmoved.buffer()();

  // a keeps 60 of its 100, b all 37, c nothing; unmoved has room and stays where it is.
  ASSERT_TRUE(reserve_together(
      runtime, {{&a, 1000, 60}, {&b, 38, 37}, {&c, 999, 0}, {&unmoved, 2000, 3000}}));
  EXPECT_GE(a.capacity(), 1000u);
  EXPECT_GE(b.capacity(), 74u);  // at least doubled
  EXPECT_GE(c.capacity(), 999u);
  EXPECT_EQ(unmoved.buffer()(), unmoved_buffer);

  const std::vector<cl_uint> a_kept = download<cl_uint>(runtime, a.buffer(), 60);
  const std::vector<cl_uint> a_before = values_of(1, 100);
  EXPECT_EQ(a_kept, std::vector<cl_uint>(a_before.begin(), a_before.begin() + 60));
  EXPECT_EQ(download<cl_uint>(runtime, b.buffer(), 37), values_of(2, 37));
  EXPECT_EQ(download<cl_uint>(runtime, unmoved.buffer(), 3000), values_of(4, 3000));

  // Writing every grown array whole leaves the others as they were.
  fill_with(runtime, c, values_of(5, c.capacity()));
  fill_with(runtime, a, values_of(6, a.capacity()));
  EXPECT_EQ(download<cl_uint>(runtime, b.buffer(), 37), values_of(2, 37));
  EXPECT_EQ(download<cl_uint>(runtime, c.buffer(), c.capacity()), values_of(5, c.capacity()));

  EXPECT_FALSE(reserve_together(runtime, {{&a, 10, 10}, {&b, 1, 1}}));
}

// A grown array's old buffer is held (its bytes counted) until the budget's owner releases it;
// a growth that fits the limit only without the held buffers releases them instead of refusing.
TEST_F(DeviceArrays, ReplacedBuffersWaitForTheirRelease) {
  ClRuntime& runtime = shared_runtime();
  DeviceMemoryBudget budget = roomy_budget();
  budget.limit = 1000 * sizeof(cl_uint);
  DeviceArray<cl_uint> a("a", budget);
  ASSERT_TRUE(a.reserve(runtime, 100, 0));
  EXPECT_TRUE(budget.retired.empty());  // nothing replaced yet
  fill_with(runtime, a, values_of(1, 100));
  const cl_mem first = a.buffer()();

  ASSERT_TRUE(a.reserve(runtime, 200, 100));
  ASSERT_EQ(budget.retired.size(), 1u);
  EXPECT_EQ(budget.retired[0](), first);
  EXPECT_EQ(budget.retired_bytes, 100 * sizeof(cl_uint));
  EXPECT_EQ(budget.in_use, a.capacity() * sizeof(cl_uint));
  EXPECT_EQ(download<cl_uint>(runtime, a.buffer(), 100), values_of(1, 100));

  // 750 beside the 200 in use and the 100 held would pass the limit of 1000 (elements): the
  // held buffer goes first, then the one replaced is held.
  ASSERT_TRUE(a.reserve(runtime, 750, 200));
  ASSERT_EQ(budget.retired.size(), 1u);
  EXPECT_EQ(budget.retired_bytes, 200 * sizeof(cl_uint));
  EXPECT_EQ(download<cl_uint>(runtime, a.buffer(), 100), values_of(1, 100));

  budget.release_retired();
  EXPECT_TRUE(budget.retired.empty());
  EXPECT_EQ(budget.retired_bytes, 0u);
}

// Arrays that grow together hold their old buffers beside the new ones: 300 + 300 elements in
// use, each grown to 400 in one growth, take 1,400 at once, past a limit of 1,000 (without
// counting the first array's old buffer the second would fit).
TEST_F(DeviceArrays, GrowingTogetherCountsEveryReplacedBuffer) {
  ClRuntime& runtime = shared_runtime();
  DeviceMemoryBudget budget = roomy_budget();
  budget.limit = 1000 * sizeof(cl_uint);
  DeviceArray<cl_uint> a("a", budget), b("b", budget);
  ASSERT_TRUE(reserve_together(runtime, {{&a, 300, 0}, {&b, 300, 0}}));
  EXPECT_THROW(reserve_together(runtime, {{&a, 400, 300}, {&b, 400, 300}}), std::runtime_error);
  // The arrays have not moved: a refusal comes before any allocation.
  EXPECT_EQ(a.capacity(), 300u);
  EXPECT_EQ(b.capacity(), 300u);
  EXPECT_TRUE(budget.retired.empty());
}

}  // namespace
}  // namespace radiosity
