// detect_target's output: a YAML list with one entry per image, in order, each on one line:
//   - {image: PATH, ok: true, pose: {translation: [x, y, z], rotation: [qx, qy, qz, qw]}, rms_px: R, corners: N}
//   - {image: PATH, ok: false, reason: TEXT}
// pose = camera_T_target (pose of the target in the camera frame, metres), the same form as a samples file's
// `camera` field, so entries can be pasted into a samples file. A symmetric target's entry adds
// `symmetric: {translation, rotation}`, the turn to the image's other reading (Detection::target_T_turned), as a
// samples file's `symmetric` field.
#pragma once

#include <string>

#include "handeye_ata/core/types.h"
#include "handeye_ata/detection/detector.h"

namespace handeye_ata {

/// The line for one image (ending in a newline); a detection that is not ok gives the failure form.
std::string detectionEntry(const std::string& image, const Detection& detection);
/// The failure form for an image that could not be processed at all.
std::string failureEntry(const std::string& image, const std::string& reason);

/// A samples-file sample of a detection with a pose (core/types.h): camera_T_target, its covariance, and the
/// corners in the camera model of a samples file (cornersInSampleModel, which `model` receives) with their ids into
/// overlay.h's allTargetPoints(target) (no ids for a view of every point). The robot pose is left to the caller.
Sample sampleFromDetection(const Detection& detection, const PinholeCamera& camera, const Target& target,
                           CameraModel* model);

}  // namespace handeye_ata
