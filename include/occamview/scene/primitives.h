#pragma once
// Analytic scenes with exact ground truth, for tests.

#include "occamview/scene/scene.h"

namespace occamview {

struct BoxRoomConfig {
  Vec3f size_m{4.f, 3.f, 2.5f};  ///< inner size; the room spans [0, size] in x, y, z
  bool with_object = true;       ///< a 0.5 m cube ("box" object) on the floor
  Vec3f object_min_m{2.5f, 1.0f, 0.f};
  float object_size_m = 0.5f;
};

/// Closed box room: floor (instance 0), ceiling (1), four walls (2..5, facing inward) and
/// optionally one cube object (6). Faces point into the room.
Scene makeBoxRoom(const BoxRoomConfig& config = {});

/// Axis-aligned cube mesh [min, min + size] with outward faces.
Mesh makeCube(const Vec3f& min, float size, Rgb8 color);
/// UV sphere (stacks x slices) with outward faces.
Mesh makeSphere(const Vec3f& center, float radius, int stacks, int slices, Rgb8 color);
/// Square plane of half-size `half_m` at height z, facing +z.
Mesh makePlane(float z, float half_m, Rgb8 color);

}  // namespace occamview
