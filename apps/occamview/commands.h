#pragma once
// The CLI's verbs. Each register function adds its subcommands to the app; when one of them is
// parsed, its callback stores the work to do in `action` (run by main, which reports errors).

#include <CLI/CLI.hpp>

#include <functional>

namespace occamview::cli {

using Action = std::function<int()>;

void registerSceneCommands(CLI::App& app, Action& action);
void registerRenderCommand(CLI::App& app, Action& action);
void registerGridCommands(CLI::App& app, Action& action);
void registerPlanCommand(CLI::App& app, Action& action);
void registerRunCommands(CLI::App& app, Action& action);
void registerExperimentCommands(CLI::App& app, Action& action);

}  // namespace occamview::cli
