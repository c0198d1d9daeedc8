// my-occamview: the `occamview` command line with this example's strategies registered.
//   my-occamview run --scene S --method frugal --budgets 40 -o runs/frugal
//   my-occamview run --print-config      # lists frugal and near-depth among the strategies

#include <occamview/cli/cli.h>

#include "plugins.h"

int main(int argc, char** argv) {
  example::registerPlugins();
  return occamview::cli::main(argc, argv);
}
