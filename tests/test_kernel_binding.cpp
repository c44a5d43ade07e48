// Kernels bound by argument name (host/solve/opencl/kernel_binding.h): the host's signature is
// the kernel's argument list, set_from binds the members named as arguments unless they were set
// since the last launch, and a launch with an argument never set is refused.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "cl/kernel_source.h"
#include "opencl_test_support.h"
#include "solve/opencl/hierarchy_kernels.h"

namespace radiosity {
namespace {

using namespace test_support;

// The index, the type and the name of each argument come from its place in the list.
static_assert(UndoSplits::node_count == 0 && UndoSplits::first_child == 1);
static_assert(std::is_same_v<std::tuple_element_t<UndoSplits::node_count, UndoSplits::Types>,
                             cl_int>);
static_assert(std::is_same_v<std::tuple_element_t<UndoSplits::first_child, UndoSplits::Types>,
                             WriteArgument<cl_int>>);
static_assert(std::is_same_v<std::tuple_element_t<GatherLinks::sent, GatherLinks::Types>,
                             ReadArgument<cl_float4>>);
// A nested list takes its place: the oracle's arguments follow the areas in decide_links.
static_assert(DecideLinks::radiosity == DecideLinks::areas + 1);
static_assert(std::tuple_size_v<DecideLinks::Types> == 23);

// What undo_splits reads, under its arguments' names.
struct UndoSplitsArrays {
  DeviceBuffer<cl_int> first_child;
  cl_int node_count = 0;
};

// A source whose count is not of the argument's type: it binds nothing.
struct SizeCount {
  size_t node_count = 4;
};

using KernelBinding = OpenClTest;

BoundKernel<UndoSplits> undo_splits_kernel(ClRuntime& runtime) {
  return BoundKernel<UndoSplits>(
      runtime.build("hierarchy_refine",
                    program_source("hierarchy_refine.cl"), kGroupOptions));
}

DeviceBuffer<cl_int> tree(ClRuntime& runtime, const std::vector<cl_int>& first_child) {
  return DeviceBuffer<cl_int>(upload(runtime, first_child));
}

TEST_F(KernelBinding, RefusesALaunchWithAnArgumentNeverSet) {
  ClRuntime& runtime = shared_runtime();
  BoundKernel<UndoSplits> undo = undo_splits_kernel(runtime);
  undo.set<UndoSplits::node_count>(cl_int(4));
  try {
    undo.launch(runtime, kGroupSize);
    FAIL() << "launched without first_child";
  } catch (const std::logic_error& error) {
    EXPECT_EQ(std::string(error.what()), "undo_splits launched without its argument first_child");
  }
  // A size_t count is no int argument's value.
  BoundKernel<UndoSplits> counted = undo_splits_kernel(runtime);
  counted.set<UndoSplits::first_child>(tree(runtime, {-1})).set_from(SizeCount{});
  try {
    counted.launch(runtime, kGroupSize);
    FAIL() << "launched without node_count";
  } catch (const std::logic_error& error) {
    EXPECT_EQ(std::string(error.what()), "undo_splits launched without its argument node_count");
  }
}

TEST_F(KernelBinding, SetsTheMembersNamedAsArgumentsUnlessSetSinceTheLastLaunch) {
  ClRuntime& runtime = shared_runtime();
  BoundKernel<UndoSplits> undo = undo_splits_kernel(runtime);
  const std::vector<cl_int> first_child = {5, -1, 2, 9, 1};
  UndoSplitsArrays source{tree(runtime, first_child), 4};
  const DeviceBuffer<cl_int> other = tree(runtime, first_child);
  // Set by name since the last launch: set_from leaves it.
  undo.set<UndoSplits::first_child>(other).set_from(source);
  undo.launch(runtime, kGroupSize);
  EXPECT_EQ(download<cl_int>(runtime, other, 5), std::vector<cl_int>({-1, -1, 2, -1, 1}));
  EXPECT_EQ(download<cl_int>(runtime, source.first_child, 5), first_child);
  // After the launch, set_from binds both of the source's.
  undo.set_from(source);
  undo.launch(runtime, kGroupSize);
  EXPECT_EQ(download<cl_int>(runtime, source.first_child, 5),
            std::vector<cl_int>({-1, -1, 2, -1, 1}));
}

}  // namespace
}  // namespace radiosity
