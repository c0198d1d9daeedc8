#pragma once
// The parts of the extension module, one per source file; module.cpp calls them in this order.

#include <pybind11/pybind11.h>

namespace occamview::python {

void bindScene(pybind11::module_& m);     ///< scene_py.cpp: Scene, importers
void bindEpisode(pybind11::module_& m);   ///< episode_py.cpp: Config, run_episode, Env, selectors
void bindAnalysis(pybind11::module_& m);  ///< analysis_py.cpp: metrics, proxies, AC, dumps
void bindReplay(pybind11::module_& m);    ///< replay_py.cpp: Replay (recorded RGB-D sequences)

}  // namespace occamview::python
