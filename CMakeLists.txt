cmake_minimum_required(VERSION 3.10)
project(handeye_ata)

# ---- build settings ----
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Warnings that cost nothing are errors: a missing return, a format string from data, a polymorphic class
# deleted through a base without a virtual destructor.
add_compile_options(-Wall -Wextra -Wpedantic -Werror=return-type -Werror=format-security
  -Werror=delete-non-virtual-dtor -Werror=init-self)
# Each library links everything it calls: a lower layer that calls a higher one fails to link.
set(CMAKE_SHARED_LINKER_FLAGS "${CMAKE_SHARED_LINKER_FLAGS} -Wl,--no-undefined")

# ---- dependencies (one find_package each) ----
find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs geometry_msgs sensor_msgs std_srvs tf2 tf2_ros tf2_eigen tf2_msgs rosbag topic_tools visualization_msgs
  cv_bridge image_transport message_filters message_generation camera_calibration_parsers image_geometry)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(apriltag REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(PNG REQUIRED)

# ---- Python package (src/handeye_ata, setup.py): pose maths, package paths, the session simulator ----
# Before generate_messages(), so that handeye_ata.msg and handeye_ata.srv join it.
catkin_python_setup()

# ---- messages and services ----
add_message_files(FILES Residual.msg Status.msg SampleInfo.msg TargetDetection.msg StereoTargetDetection.msg
  TargetDetectorStatus.msg ReprojectionError.msg OperatingState.msg CrossValidation.msg SetupMistake.msg)
add_service_files(FILES ComputeHandEye.srv RemoveSample.srv FileOperation.srv ListSamples.srv SuggestNextPose.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

# ---- what a downstream package gets ----
# The public headers need Eigen, Ceres (solvers), yaml-cpp and OpenCV (detection): the CFG_EXTRAS file finds
# them again in the downstream package and adds their targets and include directories.
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES handeye_ata_core handeye_ata_solvers handeye_ata_pipeline handeye_ata_io handeye_ata_detection
    handeye_ata_ros
  CATKIN_DEPENDS roscpp std_msgs geometry_msgs sensor_msgs std_srvs tf2 tf2_ros tf2_eigen tf2_msgs rosbag
    topic_tools cv_bridge image_transport message_filters message_runtime camera_calibration_parsers image_geometry
  DEPENDS EIGEN3
  CFG_EXTRAS handeye_ata-extras.cmake)

# The layers, lowest first (docs/architecture.md); a library links only the layers below it, and
# test/layers checks that no file includes a layer above its own.
#   core       poses, SE(3), samples, motions, noise model, pairing, YAML helpers      Eigen, yaml-cpp; no ROS
#   solvers    one method per file, the registry, the refinements                      + Ceres
#   pipeline   calibrate(): consensus, stereo model, solver + refinement, validation
#   io         the samples and result files, solver and node settings, the samples store
#   detection  targets, camera models, corners, PnP, rendering (beside the core)       OpenCV, apriltag, cairo
#   ros        conversions, the nodes' classes, bag reading                            roscpp, tf2, rosbag
#   bench      the benchmark against OpenCV
set(HANDEYE_LIB_DESTINATIONS
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})

# ---- core ----
add_library(handeye_ata_core
  src/core/se3.cpp src/core/text.cpp src/core/types.cpp src/core/noise.cpp src/core/motions.cpp
  src/core/pairing.cpp src/core/pause.cpp src/core/projection.cpp src/core/synthetic.cpp src/core/yaml_util.cpp
  src/core/rectification.cpp src/core/rcm_chain.cpp src/core/workspace.cpp src/core/visibility.cpp
  src/core/pose_stream.cpp src/core/time_offset.cpp)
target_include_directories(handeye_ata_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(handeye_ata_core PUBLIC yaml-cpp)

# ---- solvers ----
add_library(handeye_ata_solvers
  src/solvers/common.cpp src/solvers/registry.cpp src/solvers/tsai.cpp src/solvers/park.cpp
  src/solvers/daniilidis.cpp src/solvers/idq.cpp src/solvers/ata.cpp src/solvers/ceres_pose.cpp
  src/solvers/pose_costs.cpp src/solvers/refine_motion.cpp src/solvers/refine_pose.cpp
  src/solvers/refine_reprojection.cpp src/solvers/eiv_problem.cpp src/solvers/variance_components.cpp)
target_link_libraries(handeye_ata_solvers PUBLIC handeye_ata_core Ceres::ceres)

# ---- pipeline ----
add_library(handeye_ata_pipeline
  src/pipeline/calibration.cpp src/pipeline/consensus.cpp src/pipeline/diagnosis.cpp src/pipeline/fit.cpp
  src/pipeline/stereo.cpp src/pipeline/validation.cpp src/pipeline/next_pose.cpp src/pipeline/time_offset.cpp
  src/pipeline/symmetry.cpp)
target_link_libraries(handeye_ata_pipeline PUBLIC handeye_ata_solvers)

# ---- io ----
add_library(handeye_ata_io
  src/io/yaml_io.cpp src/io/options_io.cpp src/io/node_settings.cpp src/io/sample_store.cpp
  src/io/calibration_file.cpp src/io/image_poses.cpp src/io/next_pose_settings.cpp src/io/pose_csv.cpp)
target_link_libraries(handeye_ata_io PUBLIC handeye_ata_pipeline)

# ---- detection ----
add_library(handeye_ata_detection
  src/detection/yaml_fields.cpp src/detection/apriltag_family.cpp src/detection/aruco_dictionary.cpp
  src/detection/target.cpp
  src/detection/camera_model.cpp src/detection/detector.cpp src/detection/stereo.cpp src/detection/render.cpp
  src/detection/board_drawing.cpp src/detection/detection_io.cpp src/detection/detector_settings.cpp
  src/detection/overlay.cpp src/detection/view_model.cpp)
target_include_directories(handeye_ata_detection PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(handeye_ata_detection PUBLIC handeye_ata_core ${OpenCV_LIBS}
  PRIVATE apriltag::apriltag apriltag::apriltag-utils PkgConfig::CAIRO PNG::PNG)

# ---- ros ----
add_library(handeye_ata_ros
  src/ros/conversions.cpp src/ros/sample_collector.cpp src/ros/calibrator_node.cpp src/ros/result_publisher.cpp
  src/ros/bag_collection.cpp src/ros/target_detector.cpp src/ros/image_detection.cpp
  src/ros/calibration_overlay.cpp src/ros/camera_models.cpp src/ros/next_pose_advisor.cpp
  src/ros/auto_collector.cpp src/ros/stereo_pairing.cpp)
target_include_directories(handeye_ata_ros PUBLIC include ${CATKIN_DEVEL_PREFIX}/include ${catkin_INCLUDE_DIRS})
target_link_libraries(handeye_ata_ros PUBLIC handeye_ata_io handeye_ata_detection ${catkin_LIBRARIES})
add_dependencies(handeye_ata_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

# ---- bench ----
# OpenCV's calibrateHandEye is the benchmark's comparison; it is never linked into the solvers.
add_library(handeye_ata_bench
  src/bench/datasets.cpp src/bench/opencv_handeye.cpp src/bench/stats.cpp src/bench/harness.cpp
  src/bench/synthetic_bench.cpp src/bench/unknown_noise_bench.cpp src/bench/noise_model_bench.cpp src/bench/speed_bench.cpp src/bench/real_bench.cpp
  src/bench/samples_bench.cpp src/bench/guided_bench.cpp src/bench/time_offset_bench.cpp
  src/bench/mistakes_bench.cpp)
target_include_directories(handeye_ata_bench PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(handeye_ata_bench PUBLIC handeye_ata_io ${OpenCV_LIBS})

# ---- executables: tools and nodes (main() only) ----
set(HANDEYE_TOOLS
  handeye_calibrate:handeye_ata_io handeye_synth:handeye_ata_io handeye_bench:handeye_ata_bench
  detect_target:handeye_ata_ros make_target:handeye_ata_detection render_target:handeye_ata_ros
  handeye_bench_detection:handeye_ata_ros handeye_from_bag:handeye_ata_ros handeye_bench_guided:handeye_ata_bench
  handeye_time_offset:handeye_ata_io)
set(HANDEYE_NODES handeye_calibrator handeye_publisher target_detector handeye_overlay auto_collect)
set(HANDEYE_EXECUTABLES "")
foreach(entry ${HANDEYE_TOOLS})
  string(REPLACE ":" ";" parts "${entry}")
  list(GET parts 0 tool)
  list(GET parts 1 lib)
  add_executable(${tool} src/tools/${tool}.cpp)
  target_link_libraries(${tool} ${lib} Boost::program_options)
  list(APPEND HANDEYE_EXECUTABLES ${tool})
endforeach()
target_link_libraries(handeye_bench_guided handeye_ata_ros)  # camera files and the target, as the nodes read them
foreach(node ${HANDEYE_NODES})
  add_executable(${node} src/nodes/${node}_node.cpp)
  target_link_libraries(${node} handeye_ata_ros)
  list(APPEND HANDEYE_EXECUTABLES ${node})
endforeach()

# ---- install ----
install(TARGETS handeye_ata_core handeye_ata_solvers handeye_ata_pipeline handeye_ata_io handeye_ata_detection
  handeye_ata_ros handeye_ata_bench ${HANDEYE_LIB_DESTINATIONS})
install(TARGETS ${HANDEYE_EXECUTABLES} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/handeye_ata/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES plugin.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/handeye_client scripts/simulate_bag scripts/handeye_demo scripts/crtk_arm_sim
  scripts/handeye_demo_auto scripts/view_screenshot scripts/plot_benchmarks.py scripts/plot_guided.py
  scripts/rqt_handeye scripts/rqt_screenshot scripts/handeye_import_visp
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- tests ----
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Test code is compiled at -O1: it calls the libraries (built as configured) and runs little arithmetic of its
  # own, and -O3's inlining of its Eigen and gtest templates costs a fifth of the test build for nothing.
  set(HANDEYE_TEST_COMPILE_OPTIONS -O1)

  # The paths of this checkout (the package's folder, the built tools) are compiled into test_paths.cpp only: every
  # other test source then compiles the same in any clone, and ccache (which the Makefile uses) shares its objects.
  add_library(handeye_ata_test_paths STATIC test/common/test_paths.cpp)
  target_compile_definitions(handeye_ata_test_paths PRIVATE HANDEYE_TEST_PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    HANDEYE_TEST_TOOLS_DIR="${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}")

  # The layer order itself, and that its check catches a violation (a fixture tree with core including the
  # pipeline, written at configure time).
  add_test(NAME layer_order COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_layers.cmake)
  set(layer_fixture ${CMAKE_CURRENT_BINARY_DIR}/layer_fixture)
  file(WRITE ${layer_fixture}/include/handeye_ata/core/bad.h "#include \"handeye_ata/pipeline/calibration.h\"\n")
  file(WRITE ${layer_fixture}/src/detection/bad.cpp "#include <ros/ros.h>\n")
  add_test(NAME layer_order_catches_violations COMMAND ${CMAKE_COMMAND} -DROOT=${layer_fixture}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_layers.cmake)
  set_tests_properties(layer_order_catches_violations PROPERTIES PASS_REGULAR_EXPRESSION
    "2 include\\(s\\) against the layer order:.*include/handeye_ata/core/bad.h \\(core\\) includes a higher.*src/detection/bad.cpp \\(detection\\) is ROS-free")

  # Unit tests (gtest, no master): one binary per layer, linking that layer; its files mirror the layer's sources
  # (test/core holds the ROS-free layers' tests, test/detection and test/ros their layers'). One binary per layer
  # instead of one per file: the layer's tests build and link once, and `make test-fast` runs them in a minute.
  set(HANDEYE_UNIT_core se3 motions synthetic pairing pause yaml_util workspace time_offset projection rectification)
  set(HANDEYE_UNIT_solvers solvers ata variance_components eiv_problem refine_reprojection)
  set(HANDEYE_UNIT_pipeline next_pose time_offset_refinement refine calibration stereo consensus validation
    diagnosis symmetry)
  set(HANDEYE_UNIT_io yaml_io options_io sample_store node_settings calibration_file pose_csv)
  set(HANDEYE_UNIT_detection target camera_model render detector stereo board_drawing detector_settings overlay)
  set(HANDEYE_UNIT_ros conversions bag_collection camera_models sample_collector stereo_pairing)
  set(HANDEYE_UNIT_LAYERS core solvers pipeline io detection ros)
  foreach(layer ${HANDEYE_UNIT_LAYERS})
    set(dir core)
    if(layer STREQUAL "detection" OR layer STREQUAL "ros")
      set(dir ${layer})
    endif()
    set(files "")
    foreach(name ${HANDEYE_UNIT_${layer}})
      list(APPEND files test/${dir}/test_${name}.cpp)
    endforeach()
    catkin_add_gtest(unit_${layer} ${files})
    target_compile_options(unit_${layer} PRIVATE ${HANDEYE_TEST_COMPILE_OPTIONS})
    target_link_libraries(unit_${layer} handeye_ata_${layer} handeye_ata_test_paths GTest::gtest_main)
  endforeach()
  # The projection formula against OpenCV's projectPoints, the stereo extrinsic from a rectification against
  # OpenCV's stereoRectify.
  target_link_libraries(unit_core ${OpenCV_LIBS})
  target_include_directories(unit_core PRIVATE ${OpenCV_INCLUDE_DIRS})

  # Every solver against OpenCV's calibrateHandEye on the same data (OpenCV through the benchmark library).
  catkin_add_gtest(unit_bench test/core/test_solvers_opencv.cpp)
  target_compile_options(unit_bench PRIVATE ${HANDEYE_TEST_COMPILE_OPTIONS})
  target_link_libraries(unit_bench handeye_ata_bench GTest::gtest_main)

  # The command-line tools, run as the user runs them.
  catkin_add_gtest(tools_test test/core/test_tools.cpp test/detection/test_detection_tools.cpp)
  target_compile_options(tools_test PRIVATE ${HANDEYE_TEST_COMPILE_OPTIONS})
  target_link_libraries(tools_test handeye_ata_detection handeye_ata_io handeye_ata_test_paths GTest::gtest_main)
  add_dependencies(tools_test handeye_calibrate handeye_synth handeye_time_offset detect_target make_target
    render_target)
  # The offline tools under hostile input: mutated samples, settings, command lines, cameras, targets and images,
  # fixed seeds, a few hundred cases of each kind (`make fuzz` runs a longer campaign).
  add_test(NAME fuzz_tools COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/fuzz/fuzz_tools.py
    --bin-dir $<TARGET_FILE_DIR:handeye_calibrate> --package-dir ${CMAKE_CURRENT_SOURCE_DIR} --cases 200)
  # The documentation: every Markdown link and #anchor of README.md and docs/ resolves, and the README stays short;
  # and that the checker itself finds broken links (a tree of its own). No build needed.
  add_test(NAME docs_links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/docs/check_links.py
    ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME docs_links_checker COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/docs/test_check_links.py)

  # Writes the synthetic test bags (never committed: each test generates its own).
  add_executable(make_test_bag test/ros/make_test_bag.cpp)
  target_compile_options(make_test_bag PRIVATE ${HANDEYE_TEST_COMPILE_OPTIONS})
  target_link_libraries(make_test_bag handeye_ata_ros Boost::program_options)
  add_dependencies(tests make_test_bag)
  add_dependencies(unit_ros make_test_bag)

  # rostests: the nodes under a real master.
  add_rostest_gtest(test_target_detector_node test/ros/target_detector.test test/ros/test_target_detector_node.cpp)
  target_compile_options(test_target_detector_node PRIVATE ${HANDEYE_TEST_COMPILE_OPTIONS})
  target_link_libraries(test_target_detector_node handeye_ata_ros handeye_ata_test_paths GTest::gtest)
  add_dependencies(test_target_detector_node target_detector)
  foreach(t replay bad_input resume publish hardening time_offset live_vs_bag)
    add_rostest(test/ros/${t}.test DEPENDENCIES handeye_calibrator handeye_publisher handeye_from_bag make_test_bag)
  endforeach()
  add_rostest(test/ros/diagnosis.test DEPENDENCIES handeye_calibrator handeye_synth)
  add_rostest(test/ros/end_to_end.test DEPENDENCIES target_detector handeye_calibrator handeye_publisher
    handeye_overlay handeye_from_bag handeye_calibrate render_target)
  add_rostest(test/ros/auto_collect.test DEPENDENCIES target_detector handeye_calibrator auto_collect render_target)
  add_rostest(test/ros/dvrk_real.test DEPENDENCIES target_detector handeye_calibrator handeye_overlay render_target)
  add_rostest(test/ros/dvrk_stream.test DEPENDENCIES target_detector handeye_calibrator render_target)
  add_rostest(test/ros/symmetric.test DEPENDENCIES target_detector handeye_calibrator render_target)
  # rqt_handeye's widget under Xvfb on a live calibrator.
  add_rostest(test/ros/rqt_handeye.test DEPENDENCIES handeye_calibrator make_test_bag)

  # The Python package's unit tests (test/python) with pytest, through catkin's test wrapper: the devel space's
  # environment, a JUnit file in the test results (catkin_test_results) and a ctest entry that fails when a
  # test fails.
  catkin_run_tests_target(pytest python pytest-python.xml
    COMMAND "${PYTHON_EXECUTABLE} -m pytest -p no:cacheprovider -q ${CMAKE_CURRENT_SOURCE_DIR}/test/python --junit-xml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-python.xml")
endif()
