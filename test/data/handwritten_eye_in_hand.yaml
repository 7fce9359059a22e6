# A samples file written in the documented format (docs/file_formats.md), for test_tools.
# The camera is mounted on the tool at translation [0.05, -0.02, 0.1] m, rotated 90 deg about the tool's z
# axis: pose of camera_optical in tool = {translation: [0.05, -0.02, 0.1], rotation: [0, 0, 0.7071068, 0.7071068]}.
# The target lies in the base frame at [0.6, 0, 0], upside down (180 deg about x). Values rounded to 1e-9.
format: handeye_ata/samples-1
setup: eye_in_hand
frames: {robot_base: base, robot_effector: tool, camera: camera_optical, camera_right: camera_right_optical, target: target}
samples:
  - stamp: 1.0
    robot:  {translation: [0.55, 0.0, 0.35], rotation: [0.000000000, 0.996194698, 0.000000000, 0.087155743]}
    camera: {translation: [0.020000000, 0.038463525, 0.253365122], rotation: [0.061628417, -0.061628417, 0.704416026, 0.704416026]}
  - stamp: 2.0
    robot:  {translation: [0.60, 0.05, 0.34], rotation: [0.972191672, 0.194438334, 0.000000000, 0.130526192]}
    camera: {translation: [-0.021773940, 0.051645212, 0.241104429], rotation: [0.092295956, -0.092295956, -0.549954659, 0.824931989]}
  - stamp: 3.0
    robot:  {translation: [0.50, -0.04, 0.33], rotation: [0.092097414, 0.920974139, 0.276292242, 0.258819045]}
    camera: {translation: [-0.127798038, -0.018127267, 0.206617703], rotation: [-0.012355416, -0.378380820, 0.586104353, 0.716349765]}
  - stamp: 4.0
    robot:  {translation: [0.62, 0.02, 0.36], rotation: [0.702856869, 0.702856869, 0.100408124, 0.043619387]}
    camera: {translation: [-0.072307661, 0.098510253, 0.245725398], rotation: [-0.040155701, -0.101842830, -0.000000012, 0.993989717]}
  - stamp: 5.0
    robot:  {translation: [0.57, -0.06, 0.32], rotation: [0.277928761, 0.926429205, -0.185285841, 0.173648178]}
    camera: {translation: [0.162961454, -0.089396863, 0.158902564], rotation: [0.253804679, 0.008229071, 0.458559061, 0.851609685]}
