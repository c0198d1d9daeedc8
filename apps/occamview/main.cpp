// occamview: the command-line interface (occamview/cli/cli.h).

#include "occamview/cli/cli.h"

int main(int argc, char** argv) { return occamview::cli::main(argc, argv); }
