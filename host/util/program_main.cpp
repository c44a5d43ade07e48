// The exit codes every program of the project shares: 2 for bad input, 1 for any other failure.
#include "util/program_main.h"

#include <cstdio>
#include <new>

#include "util/input_error.h"

namespace radiosity {

int run_main(int (*run)(int, char**), int argc, char** argv, const char* out_of_memory_advice) {
  try {
    return run(argc, argv);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory%s\n", out_of_memory_advice);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace radiosity
