// The `occamview._occamview` extension: error types, then the bindings of each file.

#include <pybind11/pybind11.h>

#include "bindings.h"
#include "occamview/core/error.h"
#include "occamview/episode/episode.h"

PYBIND11_MODULE(_occamview, m) {
  namespace py = pybind11;
  using namespace occamview;
  m.doc() =
      "OccamView: frame-budgeted active 3D Gaussian reconstruction (C++ core). Poses are 4x4 float64 "
      "camera-to-world matrices T_W_C, OpenCV camera axes (x right, y down, z forward), world z up, metres.";
  // Translators are tried from the last registered to the first: the base class goes first.
  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);
  py::register_exception<FormatError>(m, "FormatError", PyExc_ValueError);
  py::register_exception<IoError>(m, "IoError", PyExc_OSError);
  py::register_exception<NotFoundError>(m, "NotFoundError", PyExc_LookupError);
  m.attr("git_revision") = gitRevision();
  python::bindScene(m);
  python::bindEpisode(m);
  python::bindAnalysis(m);
  python::bindReplay(m);
}
