// Wire forms of cameras and their runs (luxpose.v1 Camera, Intrinsics, Run, ...), both
// ways. Pure functions; safe from any thread.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/run.pb.h"
#include "model/camera.h"
#include "model/records.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

// The five radial-tangential terms k1 k2 p1 p2 k3 of the deprecated fields, for clients
// that show them.
std::array<double, 5> LegacyTerms(const v1::Intrinsics& p);
void ToProto(const Intrinsics& in, v1::Intrinsics* p);
// A radial-tangential camera from an old client may give only k1..k3.
Intrinsics FromProto(const v1::Intrinsics& p);
// The camera's vision config, when the message carries intrinsics and a marker.
std::optional<VisionConfig> VisionFromProto(const v1::Camera& p);
// Sets the message's intrinsics and marker.
void ToProto(const VisionConfig& v, v1::Camera* p);

// A camera as a client registers it: boundaries left at the default when the message
// has none, min_samples_per_range 0 meaning the default. Unchecked (ValidateCamera).
Camera FromProto(const v1::Camera& p);
// INVALID_ARGUMENT when `p` holds an enum value the contract does not define (a
// distortion_model other than RADIAL_TANGENTIAL or FISHEYE), which FromProto could
// only guess at.
Status CheckEnums(const v1::Camera& p);
// A camera with where its aliases point (`serving_version`: production, 0 when none).
void ToProto(const Camera& c, int64_t serving_version,
             const std::map<std::string, int64_t>& aliases, v1::Camera* p);

void ToProto(const Run& r, v1::Run* p);
void ToProto(const CameraDeletion& d, v1::DeleteCameraResponse* p);

}  // namespace luxpose::wire
