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
)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)

add_message_files(FILES SampleResidual.msg)
add_service_files(FILES ComputeHandEye.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES handeye_ata_core
  CATKIN_DEPENDS roscpp std_msgs geometry_msgs std_srvs message_runtime
  DEPENDS EIGEN3
)

# ---- core: no ROS header, no catkin library (see ../shared/ARCHITECTURE.md) ----
add_library(handeye_ata_core
  src/core/se3.cpp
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
foreach(tool handeye_calibrate handeye_synth handeye_bench_speed)
  add_executable(${tool} src/tools/${tool}.cpp)
  target_link_libraries(${tool} handeye_ata_core Boost::program_options)
endforeach()

install(TARGETS handeye_ata_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS handeye_calibrate handeye_synth handeye_bench_speed RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/handeye_ata/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} OPTIONAL)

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
