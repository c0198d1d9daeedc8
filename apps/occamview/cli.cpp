// The `occamview` command line as a library function (occamview/cli/cli.h). It only turns flags
// into config structs and calls the library; every library error is caught here, printed as one
// line, and returned as a non-zero status.

#include "occamview/cli/cli.h"

#include <filesystem>
#include <iostream>

#include "commands.h"
#include "occamview/core/error.h"
#include "occamview/core/memory.h"
#include "occamview/episode/episode.h"

namespace {

// A message as printed: every library message names its file, field and value, and values are
// cut (shownValue); this is the last guard against one that still runs to megabytes.
std::string printable(const std::string& msg) { return occamview::shownValue(msg, 4000); }

}  // namespace

int occamview::cli::main(int argc, char** argv) {
  occamview::keepLargeAllocationsInHeap();
  CLI::App app{
      "OccamView: frame-budgeted active 3D Gaussian reconstruction with object-conditioned "
      "view selection"};
  app.set_version_flag("--version", occamview::gitRevision());
  app.require_subcommand(1);
  occamview::cli::Action action;
  occamview::cli::registerSceneCommands(app, action);
  occamview::cli::registerRenderCommand(app, action);
  occamview::cli::registerGridCommands(app, action);
  occamview::cli::registerPlanCommand(app, action);
  occamview::cli::registerRunCommands(app, action);
  occamview::cli::registerDetectCommand(app, action);
  occamview::cli::registerExperimentCommands(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : 0;
  } catch (const occamview::Error& e) {
    std::cerr << "occamview: error: " << printable(e.what()) << "\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // An expected failure of the file system (read-only, not a directory, a symbolic-link loop):
    // the paths and the reason, as any other error. Its what() is "filesystem error: OP: REASON
    // [PATH]"; the system's reason and the paths are the part a user acts on.
    std::cerr << "occamview: error: " << e.code().message();
    if (!e.path1().empty()) std::cerr << ": " << e.path1().string();
    if (!e.path2().empty()) std::cerr << " -> " << e.path2().string();
    std::cerr << " (" << e.what() << ")\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "occamview: unexpected error: " << printable(e.what()) << "\n";
    return 2;
  }
}
