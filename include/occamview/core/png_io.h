#pragma once
// PNG reading and writing (libpng). Writers write to a temporary file and rename it, so a failed
// write never leaves a half-written image behind.

#include <cstdint>
#include <string>

#include "occamview/core/image.h"

namespace occamview {

/// 8-bit image with 1 (grey) or 3 (RGB) channels.
void writePng8(const std::string& path, const Image<std::uint8_t>& image);
/// 16-bit single-channel image.
void writePng16(const std::string& path, const Image<std::uint16_t>& image);
/// Reads an 8-bit grey/RGB/RGBA PNG; RGBA drops alpha. Throws IoError/FormatError naming the path.
Image<std::uint8_t> readPng8(const std::string& path);
/// Reads a 16-bit single-channel PNG. Throws FormatError naming the path on another layout.
Image<std::uint16_t> readPng16(const std::string& path);

/// Depth in metres → 16-bit units of 1 / units_per_metre m (rounded; 0 and NaN become 0; values
/// above 65535 units clamp): 1000 for millimetres, 5000 for the TUM RGB-D convention.
Image<std::uint16_t> depthToUnits(const DepthImage& depth, double units_per_metre);
/// depthToUnits(depth, 1000).
Image<std::uint16_t> depthToMillimetres(const DepthImage& depth);
/// A false-colour view of an instance image (a fixed hash colour per id, black for -1).
ImageRgb8 colorizeInstances(const InstanceImage& instance);

}  // namespace occamview
