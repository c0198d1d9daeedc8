#pragma once
// The strategies of this example, added to OccamView's registries by name.

namespace example {

/// Registers the `frugal` selector (method: frugal) and the `near-depth` detector
/// (detector.type: near-depth). Call once, before any episode runs.
void registerPlugins();

}  // namespace example
