// What the next-pose search's view test needs from the detection side, as core types: the target's outline (every
// point a full view yields and the corners of the printed pattern with its quiet zone) and a camera's model.
#pragma once

#include "handeye_ata/core/types.h"
#include "handeye_ata/core/visibility.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/target.h"

namespace handeye_ata {

TargetOutline targetOutline(const Target& target);
CameraModel coreCameraModel(const CameraCalibration& calibration);

}  // namespace handeye_ata
