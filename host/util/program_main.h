// The exit codes every program of the project shares: 2 for bad input, 1 for any other failure.
#pragma once

namespace radiosity {

// Runs `run`, printing an escaping exception as "error: ..." and returning its exit code:
// InputError 2, std::bad_alloc 1 with `out_of_memory_advice` (what to try instead), any other
// std::exception 1.
int run_main(int (*run)(int, char**), int argc, char** argv, const char* out_of_memory_advice = "");

}  // namespace radiosity
