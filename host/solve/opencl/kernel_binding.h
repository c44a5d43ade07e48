// Kernels whose arguments the host binds by name, from the argument lists of
// shared/kernel_args.h that also make their OpenCL signatures: an argument's index comes from its
// place in the list and what it takes from its type, so a launch cannot pass arguments out of
// step with the signature, a buffer of other elements, or a value of another type (compile
// errors), nor leave an argument unset (a logic_error at the launch).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>

#include "cl/runtime.h"
#include "shared/kernel_args.h"
#include "solve/opencl/device_array.h"
#include "solve/opencl/kernel_setup.h"

namespace radiosity {

// A buffer argument of T elements that the kernel reads, or writes.
template <typename T>
struct ReadArgument {
  using element = T;
};
template <typename T>
struct WriteArgument {
  using element = T;
};

#define HOST_ARG_INDEX(type, name) name
#define HOST_ARG_STRING(type, name) #name
#define HOST_ARG_VALUE(type, name) cl_##type
#define HOST_ARG_READ(type, name) ReadArgument<cl_##type>
#define HOST_ARG_WRITE(type, name) WriteArgument<cl_##type>
// (Its names end in _ so that no argument's name shadows them.)
#define HOST_ARG_FROM_MEMBER(type, name)                                        \
  (::radiosity::kernel_binding::set_if_held<name>(                              \
       kernel_, source_,                                                        \
       [](const auto& from_) -> decltype((from_.name)) { return from_.name; }), \
   0)

// The host's side of kernel `kernel`, whose arguments `list` declares: Signature::NAME is the
// index of argument NAME, Signature::Types what each one takes; set_from sets each argument
// not set since the kernel's last launch that names a member of `source` to that member: an
// array (a DeviceArray or DeviceBuffer, which must hold the argument's elements), or a value of
// the argument's type.
#define KERNEL_SIGNATURE(Signature, kernel, list)                                  \
  struct Signature {                                                               \
    static constexpr const char* kName = #kernel;                                  \
    enum Argument : int { list(HOST_ARG_INDEX, HOST_ARG_INDEX, HOST_ARG_INDEX) };  \
    using Types = std::tuple<list(HOST_ARG_VALUE, HOST_ARG_READ, HOST_ARG_WRITE)>; \
    static constexpr const char* kArgumentNames[] = {                              \
        list(HOST_ARG_STRING, HOST_ARG_STRING, HOST_ARG_STRING)};                  \
    template <typename Kernel, typename Source>                                    \
    static void set_from(Kernel& kernel_, const Source& source_) {                 \
      (void)std::initializer_list<int>{                                            \
          list(HOST_ARG_FROM_MEMBER, HOST_ARG_FROM_MEMBER, HOST_ARG_FROM_MEMBER)}; \
    }                                                                              \
  }

namespace kernel_binding {

template <typename Expected, typename Given>
struct Accepts : std::is_same<Expected, Given> {};
template <typename T>
struct Accepts<ReadArgument<T>, DeviceArray<T>> : std::true_type {};
template <typename T>
struct Accepts<ReadArgument<T>, DeviceBuffer<T>> : std::true_type {};
template <typename T>
struct Accepts<WriteArgument<T>, DeviceArray<T>> : std::true_type {};
template <typename T>
struct Accepts<WriteArgument<T>, DeviceBuffer<T>> : std::true_type {};

template <typename T>
struct IsArray : std::false_type {};
template <typename T>
struct IsArray<DeviceArray<T>> : std::true_type {};
template <typename T>
struct IsArray<DeviceBuffer<T>> : std::true_type {};

// Sets `argument` of `kernel`, unless set since the last launch, to the member that `get`
// reads of `source`, where it has one that is an array or a value of the argument's type (a
// size_t count of the same name is no argument's value).
template <auto argument, typename Kernel, typename Source, typename Get>
void set_if_held(Kernel& kernel, const Source& source, Get get) {
  if constexpr (std::is_invocable_v<Get, const Source&>) {
    using Member = std::decay_t<std::invoke_result_t<Get, const Source&>>;
    using Expected = std::tuple_element_t<argument, typename Kernel::Signature::Types>;
    if constexpr (IsArray<Member>::value || std::is_same_v<Member, Expected>) {
      if (!kernel.set_since_launch(argument)) kernel.template set<argument>(get(source));
    }
  }
}

template <typename T>
const T& handle(const T& value) {
  return value;
}
template <typename T>
const cl::Buffer& handle(const DeviceArray<T>& array) {
  return array.buffer();
}
template <typename T>
const cl::Buffer& handle(const DeviceBuffer<T>& buffer) {
  return buffer.buffer();
}

}  // namespace kernel_binding

// An ArgumentKeepingKernel of `Sig` (KERNEL_SIGNATURE) whose arguments are set by name:
// kernel.set<Sig::node_count>(cl_int(n)).
template <typename Sig>
class BoundKernel {
 public:
  using Signature = Sig;
  static constexpr size_t kArgumentCount = std::tuple_size_v<typename Sig::Types>;
  static_assert(kArgumentCount <= 64, "the arguments set are kept as bits of one uint64_t");

  BoundKernel() = default;
  explicit BoundKernel(const cl::Program& program)
      : kernel_(make_kernel(program, Sig::kName)) {}

  template <typename Sig::Argument argument, typename Value>
  BoundKernel& set(const Value& value) {
    using Expected = std::tuple_element_t<argument, typename Sig::Types>;
    static_assert(kernel_binding::Accepts<Expected, Value>::value,
                  "the kernel's signature takes another type for this argument");
    CL_CHECK(kernel_.setArg(argument, kernel_binding::handle(value)));
    set_ |= std::uint64_t(1) << argument;
    set_since_launch_ |= std::uint64_t(1) << argument;
    return *this;
  }

  // Each argument not set since the last launch that names a member of `source` set to it
  // (Sig::set_from): a launch sets by name first the arguments that take something else.
  template <typename Source>
  BoundKernel& set_from(const Source& source) {
    Sig::set_from(*this, source);
    return *this;
  }
  bool set_since_launch(int argument) const { return set_since_launch_ >> argument & 1; }

  // Launches over `global` work-items in groups of `local`, each argument set before.
  void launch(ClRuntime& runtime, size_t global, size_t local = kGroupSize) {
    launch(runtime, cl::NDRange(global), cl::NDRange(local));
  }
  // The same over ranges of any dimension.
  void launch(ClRuntime& runtime, const cl::NDRange& global, const cl::NDRange& local) {
    check_set();
    set_since_launch_ = 0;
    runtime.launch(kernel_, Sig::kName, global, local);
  }
  // The same, its event returned (the launch counts under the kernel's name).
  cl::Event launch_with_event(ClRuntime& runtime, size_t global, size_t local = kGroupSize) {
    check_set();
    set_since_launch_ = 0;
    return runtime.launch_with_event(kernel_, Sig::kName, cl::NDRange(global),
                                     cl::NDRange(local));
  }

  // Lets the buffers the kernel keeps go (ArgumentKeepingKernel::forget).
  void forget() { kernel_.forget(); }

 private:
  static constexpr std::uint64_t kAllSet =
      kArgumentCount == 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << kArgumentCount) - 1;

  void check_set() const {
    if (set_ == kAllSet) return;
    size_t unset = 0;
    while (set_ >> unset & 1) ++unset;
    throw std::logic_error(std::string(Sig::kName) + " launched without its argument " +
                           Sig::kArgumentNames[unset]);
  }

  ArgumentKeepingKernel kernel_;
  std::uint64_t set_ = 0;              // the arguments ever set
  std::uint64_t set_since_launch_ = 0;  // those set since the last launch
};

}  // namespace radiosity
