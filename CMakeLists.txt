cmake_minimum_required(VERSION 3.10)
project(handeye_ata)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp
  std_msgs
  geometry_msgs
  std_srvs
  message_generation
  # ROS node (issue 4)
  sensor_msgs
  tf2
  tf2_ros
  tf2_eigen
  tf2_msgs
  rosbag
  topic_tools
  # detection (issue 5)
  cv_bridge
  image_transport
  message_filters
)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)
# The Python package src/handeye_ata (setup.py): pose maths, package paths, the session simulator. Before
# generate_messages(), so that handeye_ata.msg and handeye_ata.srv join it.
catkin_python_setup()

add_message_files(FILES Residual.msg  # was SampleResidual.msg: its C++ type clashed with the core's SampleResidual
  Status.msg SampleInfo.msg  # ROS node (issue 4)
  TargetDetection.msg StereoTargetDetection.msg TargetDetectorStatus.msg  # detection (issue 5)
  ReprojectionError.msg)  # end to end (issue 6)
add_service_files(FILES ComputeHandEye.srv
  RemoveSample.srv FileOperation.srv ListSamples.srv)  # ROS node (issue 4)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES handeye_ata_core handeye_ata_detection handeye_ata_ros
  CATKIN_DEPENDS roscpp std_msgs geometry_msgs std_srvs message_runtime
    sensor_msgs tf2 tf2_ros tf2_eigen tf2_msgs rosbag topic_tools cv_bridge image_transport message_filters
  DEPENDS EIGEN3
)

# ---- core: no ROS header, no catkin library (see ../shared/ARCHITECTURE.md) ----
add_library(handeye_ata_core
  src/core/se3.cpp
  src/core/text.cpp
  src/core/types.cpp
  src/core/motions.cpp
  src/core/calibration.cpp
  src/core/synthetic.cpp
  src/core/stereo.cpp
  src/core/consensus.cpp
  src/core/validation.cpp
  src/core/projection.cpp
  src/solvers/common.cpp
  src/solvers/registry.cpp
  src/solvers/tsai.cpp
  src/solvers/park.cpp
  src/solvers/daniilidis.cpp
  src/solvers/idq.cpp
  src/solvers/ata.cpp
  src/solvers/ceres_pose.cpp
  src/solvers/refine_motion.cpp
  src/solvers/refine_pose.cpp
  src/solvers/pose_costs.cpp
  src/io/yaml_io.cpp
  src/io/options_io.cpp
)
target_include_directories(handeye_ata_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(handeye_ata_core PUBLIC Ceres::ceres yaml-cpp)

# ---- offline tools (run without a ROS master) ----
foreach(tool handeye_calibrate handeye_synth)
  add_executable(${tool} src/tools/${tool}.cpp)
  target_link_libraries(${tool} handeye_ata_core Boost::program_options)
endforeach()

install(TARGETS handeye_ata_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS handeye_calibrate handeye_synth RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/handeye_ata/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} OPTIONAL)

# ---- detection (issue 5) ----
# A core library of its own (no ROS header, no catkin library): target files, camera models, detection, PnP,
# the renderer and board drawing. It pulls in OpenCV, libapriltag and cairo, which the solver core and its
# tools do not need, so handeye_ata_core stays as light as it was.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(apriltag REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(PNG REQUIRED)
add_library(handeye_ata_detection
  src/detection/yaml_fields.cpp
  src/detection/apriltag_family.cpp
  src/detection/target.cpp
  src/detection/camera_model.cpp
  src/detection/detector.cpp
  src/detection/stereo.cpp
  src/detection/render.cpp
  src/detection/board_drawing.cpp
  src/detection/detection_io.cpp
)
target_include_directories(handeye_ata_detection PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(handeye_ata_detection PUBLIC handeye_ata_core ${OpenCV_LIBS} PRIVATE apriltag::apriltag apriltag::apriltag-utils
  PkgConfig::CAIRO PNG::PNG)
foreach(tool detect_target make_target render_target handeye_bench_detection)
  add_executable(${tool} src/tools/${tool}.cpp)
  target_link_libraries(${tool} handeye_ata_detection Boost::program_options)
endforeach()
install(TARGETS handeye_ata_detection
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS detect_target make_target render_target handeye_bench_detection
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The target_detector node (its class is in handeye_ata_ros, see the ROS node block; main() in src/nodes/).
add_executable(target_detector src/nodes/target_detector_node.cpp)
target_link_libraries(target_detector handeye_ata_ros)
install(TARGETS target_detector RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- tests ----
if(CATKIN_ENABLE_TESTING)
  set(HANDEYE_CORE_TESTS test_se3 test_motions test_solvers test_ata test_refine test_calibration test_yaml_io test_options_io test_synthetic
    test_stereo test_consensus test_validation)
  foreach(t ${HANDEYE_CORE_TESTS})
    catkin_add_gtest(${t} test/core/${t}.cpp)
    target_link_libraries(${t} handeye_ata_core GTest::gtest_main)
    target_compile_definitions(${t} PRIVATE PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
  catkin_add_gtest(test_tools test/core/test_tools.cpp)
  target_link_libraries(test_tools handeye_ata_core GTest::gtest_main)
  target_compile_definitions(test_tools PRIVATE
    HANDEYE_CALIBRATE_BIN="$<TARGET_FILE:handeye_calibrate>"
    HANDEYE_SYNTH_BIN="$<TARGET_FILE:handeye_synth>"
    TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
  add_dependencies(test_tools handeye_calibrate handeye_synth)

  # ---- detection tests (issue 5) ----
  # Targets are prefixed (detection_test_stereo vs the core's test_stereo); files mirror src/detection/.
  foreach(t test_target test_camera_model test_render test_detector test_stereo test_board_drawing)
    catkin_add_gtest(detection_${t} test/detection/${t}.cpp)
    target_link_libraries(detection_${t} handeye_ata_detection GTest::gtest_main)
    target_compile_definitions(detection_${t} PRIVATE PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
  catkin_add_gtest(test_detection_tools test/detection/test_detection_tools.cpp)
  target_link_libraries(test_detection_tools handeye_ata_detection GTest::gtest_main)
  target_compile_definitions(test_detection_tools PRIVATE PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    DETECT_TARGET_BIN="$<TARGET_FILE:detect_target>"
    MAKE_TARGET_BIN="$<TARGET_FILE:make_target>"
    RENDER_TARGET_BIN="$<TARGET_FILE:render_target>")
  add_dependencies(test_detection_tools detect_target make_target render_target)
  # rostest: the target_detector node under a real master, fed rendered images.
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_target_detector_node test/ros/target_detector.test test/ros/test_target_detector_node.cpp)
  target_link_libraries(test_target_detector_node handeye_ata_ros GTest::gtest)
  target_compile_definitions(test_target_detector_node PRIVATE PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(test_target_detector_node target_detector)
endif()

# ---- ROS node (issue 4) ----
# Core additions (no ROS header): pairing, the session's samples store, node settings, deployed results.
target_sources(handeye_ata_core PRIVATE
  src/core/pairing.cpp
  src/io/sample_store.cpp
  src/io/node_settings.cpp
  src/io/calibration_file.cpp
  src/io/yaml_util.cpp
)
if(CATKIN_ENABLE_TESTING)
  foreach(t test_pairing test_sample_store test_node_settings test_calibration_file)
    catkin_add_gtest(${t} test/core/${t}.cpp)
    target_link_libraries(${t} handeye_ata_core GTest::gtest_main)
    target_compile_definitions(${t} PRIVATE PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
endif()

# ROS layer: conversions, the shared sample collector, the nodes' classes, bag reading.
add_library(handeye_ata_ros
  src/ros/conversions.cpp
  src/ros/sample_collector.cpp
  src/ros/calibrator_node.cpp
  src/ros/result_publisher.cpp
  src/ros/bag_collection.cpp
  src/ros/target_detector.cpp  # detection (issue 5)
)
target_include_directories(handeye_ata_ros PUBLIC include ${CATKIN_DEVEL_PREFIX}/include ${catkin_INCLUDE_DIRS})
target_link_libraries(handeye_ata_ros PUBLIC handeye_ata_core handeye_ata_detection ${catkin_LIBRARIES})
add_dependencies(handeye_ata_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

add_executable(handeye_calibrator src/nodes/handeye_calibrator_node.cpp)
add_executable(handeye_publisher src/nodes/handeye_publisher_node.cpp)
add_executable(handeye_from_bag src/tools/handeye_from_bag.cpp)
target_link_libraries(handeye_calibrator handeye_ata_ros)
target_link_libraries(handeye_publisher handeye_ata_ros)
target_link_libraries(handeye_from_bag handeye_ata_ros Boost::program_options)

install(TARGETS handeye_ata_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS handeye_calibrator handeye_publisher handeye_from_bag RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/handeye_client DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Writes the synthetic test bags (never committed: each test generates its own).
  add_executable(make_test_bag test/ros/make_test_bag.cpp)
  target_link_libraries(make_test_bag handeye_ata_ros Boost::program_options)
  add_dependencies(tests make_test_bag)
  catkin_add_gtest(test_conversions test/ros/test_conversions.cpp)
  target_link_libraries(test_conversions handeye_ata_ros GTest::gtest_main)
  catkin_add_gtest(test_bag_collection test/ros/test_bag_collection.cpp)
  target_link_libraries(test_bag_collection handeye_ata_ros GTest::gtest_main)
  target_compile_definitions(test_bag_collection PRIVATE MAKE_TEST_BAG_BIN="$<TARGET_FILE:make_test_bag>")
  add_dependencies(test_bag_collection make_test_bag)
  foreach(t replay bad_input resume publish)
    add_rostest(test/ros/${t}.test DEPENDENCIES handeye_calibrator handeye_publisher handeye_from_bag make_test_bag)
  endforeach()
endif()

# ---- benchmark (issue 3) ----
# OpenCV is linked here only (the benchmark's comparison and one test of the projection formula), never
# into the solver core.
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
add_library(handeye_ata_bench
  src/bench/datasets.cpp
  src/bench/opencv_handeye.cpp
  src/bench/stats.cpp
  src/bench/harness.cpp
  src/bench/synthetic_bench.cpp
  src/bench/speed_bench.cpp
  src/bench/real_bench.cpp
)
target_include_directories(handeye_ata_bench PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(handeye_ata_bench PUBLIC handeye_ata_core ${OpenCV_LIBS} yaml-cpp)
add_executable(handeye_bench src/tools/handeye_bench.cpp)
target_link_libraries(handeye_bench handeye_ata_bench Boost::program_options)
install(TARGETS handeye_ata_bench handeye_bench
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_projection test/core/test_projection.cpp)
  target_link_libraries(test_projection handeye_ata_core ${OpenCV_LIBS} GTest::gtest_main)
  target_include_directories(test_projection PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()

# ---- end to end (issue 6) ----
# Detector settings and the image detection shared by the target_detector node and handeye_from_bag (images in
# a bag), the simulator, the demo driver, the overlay node and their tests.
target_sources(handeye_ata_detection PRIVATE src/detection/detector_settings.cpp src/detection/overlay.cpp)
target_sources(handeye_ata_ros PRIVATE src/ros/image_detection.cpp src/ros/calibration_overlay.cpp)
add_executable(handeye_overlay src/nodes/handeye_overlay_node.cpp)
target_link_libraries(handeye_overlay handeye_ata_ros)
install(TARGETS handeye_overlay RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/simulate_bag scripts/handeye_demo scripts/view_screenshot scripts/plot_benchmarks.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} OPTIONAL)
if(CATKIN_ENABLE_TESTING)
  foreach(t test_detector_settings test_overlay)
    catkin_add_gtest(detection_${t} test/detection/${t}.cpp)
    target_link_libraries(detection_${t} handeye_ata_detection GTest::gtest_main)
    target_compile_definitions(detection_${t} PRIVATE PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
  target_compile_definitions(test_bag_collection PRIVATE PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_rostest(test/ros/end_to_end.test DEPENDENCIES target_detector handeye_calibrator handeye_publisher handeye_overlay
    handeye_from_bag handeye_calibrate render_target)
endif()

# ---- Python package (src/handeye_ata, setup.py) ----
# Its unit tests (test/python) with pytest, through catkin's test wrapper: the devel space's environment, a JUnit
# file in the test results (catkin_test_results) and a ctest entry that fails when a test fails.
if(CATKIN_ENABLE_TESTING)
  catkin_run_tests_target(pytest python pytest-python.xml
    COMMAND "${PYTHON_EXECUTABLE} -m pytest -p no:cacheprovider -q ${CMAKE_CURRENT_SOURCE_DIR}/test/python --junit-xml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-python.xml")
endif()
