#pragma once
// The `occamview` command line as a library function, for programs of their own that add
// strategies (a selector, a detector, a planner) and then offer every command of the CLI with them
// present: `my-program run --scene S --method my-selector -o R`, `my-program sweep P -o DIR`, ...
// (examples/cpp, docs/extending.md).

namespace occamview::cli {

/// Parses `argv` (argv[0] is the program) and runs the command as the `occamview` binary does:
/// errors are printed as one line on stderr. Returns the exit status (0 success, 1 an error of
/// the input, 2 an unexpected one, 130 interrupted). Strategies registered before the call
/// (OCCAMVIEW_REGISTER into selectorRegistry() and the other registries) are known by name.
int main(int argc, char** argv);

}  // namespace occamview::cli
