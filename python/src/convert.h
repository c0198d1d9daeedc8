#pragma once
// Conversions between the C++ types and what Python sees: numpy arrays (checked for shape and
// dtype, with the message `what: expected (N,4,4) float64, got (4,4) float32`), plain dicts and
// lists (through JSON where the C++ side already writes JSON), and the binding classes.
//
// Conventions of the whole module: poses are 4×4 float64 camera-to-world matrices T_W_C, OpenCV
// camera axes (x right, y down, z forward), world z up, metres. Arrays handed out are copies unless
// a docstring says "view".

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "occamview/core/camera.h"
#include "occamview/core/frame.h"
#include "occamview/core/pose.h"
#include "occamview/episode/episode_config.h"
#include "occamview/objects/object_memory.h"
#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/scene/scene.h"
#include "occamview/selection/view_selector.h"
#include "occamview/splat/gaussian_map.h"

namespace occamview::python {

namespace py = pybind11;

/// "(4,4) float32" for any object (numpy.asarray of it).
std::string describeArray(py::handle obj);
/// numpy.asarray(obj) when it has `dtype` and a shape matching `shape` (-1: any length); otherwise
/// ValueError "what: expected <expected>, got <describeArray>".
py::array checkedArray(py::handle obj, const std::string& what, const std::string& dtype, const std::vector<py::ssize_t>& shape,
                       const std::string& expected);

py::array_t<double> poseToArray(const Pose& T);
/// A (4,4) float64 rigid transform (rotation orthonormal to 1e-4, last row 0 0 0 1).
Pose poseFromArray(py::handle obj, const std::string& what);
/// A (N,4,4) float64 array of rigid transforms.
std::vector<Pose> posesFromArray(py::handle obj, const std::string& what);

/// rgb (H,W,3) uint8, depth (H,W) float32, instance (H,W) int32, T_W_C (4,4) float64 (copies).
py::dict frameToDict(const Frame& f);

/// json.loads / json.dumps.
py::object fromJson(const std::string& text);
std::string toJson(py::handle obj);

/// The grid as {"states": (nx,ny,nz) uint8 (0 unknown, 1 free, 2 free near a surface, 3 occupied),
/// "origin": (3,) float64 (the corner of voxel 0), "voxel_size": float, "dims": (3,) int}. With
/// `view`, states is a read-only view of the grid's memory (valid while the grid lives unchanged).
py::dict gridToDict(const OccupancyGrid& grid, bool view, py::handle base = py::handle());
/// The inverse (a copy); ValueError naming the field on a bad shape, dtype or state.
OccupancyGrid gridFromDict(py::handle obj, const std::string& what);

/// The object memory as a list of dicts: label, weight, centroid, extent_min, extent_max (3,)
/// float64, points, observations, instances.
py::list objectsToList(const ObjectMemory& memory);
ObjectMemory objectsFromList(py::handle obj, const std::string& what);

/// Candidates as {"key": (N,) uint64, "T_W_C": (N,4,4) float64, "ig_geo": (N,) float64}.
py::dict candidatesToDict(std::span<const Candidate> candidates);
std::vector<Candidate> candidatesFromDict(py::handle obj, const std::string& what);

/// The Gaussian map as {"means" (N,3), "log_scales" (N,3), "rotations" (N,4) w x y z,
/// "opacity_logits" (N,), "rgb" (N,3) in [0,1]; plus the activated "scales" (N,3) metres and
/// "opacities" (N,)}, all float32 copies.
py::dict gaussiansToDict(const GaussianMap& map);
GaussianMap gaussiansFromDict(py::handle obj, const std::string& what);

/// A Config object or a dict of settings (applied on the defaults).
EpisodeConfig configFrom(py::handle obj, const std::string& what);
/// A Camera object, or None for the episode default (300×170, 90° horizontal field of view).
PinholeCamera cameraFrom(py::handle obj);

}  // namespace occamview::python
