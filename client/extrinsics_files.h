// The files `luxposectl camera extrinsics` reads: point pairs as CSV, and a transform
// as a 4x4 or 3x4 row-major matrix in JSON or YAML.
#pragma once

#include <string>

#include "common/status.h"
#include "luxpose/v1/extrinsics.pb.h"

namespace luxpose {

// Columns camera_x_mm, camera_y_mm, camera_z_mm, robot_x_mm, robot_y_mm, robot_z_mm (any
// order, all required). INVALID_ARGUMENT naming the line for a bad cell.
Result<v1::PointPairs> ParsePointPairsCsv(const std::string& text);

// A matrix of 16 (4x4, last row 0 0 0 1) or 12 (3x4) numbers, row-major: in JSON a
// flat or nested array, alone or under "matrix" (or "robot_T_camera"); in YAML the same
// key with a flow or block list, or OpenCV's !!opencv-matrix with data: [...]. The
// translation is in mm. INVALID_ARGUMENT for anything else.
Result<v1::Extrinsics> ParseTransformText(const std::string& text);

Result<v1::PointPairs> ReadPointPairsCsv(const std::string& path);
Result<v1::Extrinsics> ReadTransformFile(const std::string& path);

}  // namespace luxpose
