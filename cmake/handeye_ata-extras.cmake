# Included by handeye_ataConfig.cmake (catkin_package CFG_EXTRAS) in a downstream package: the public headers
# include Ceres (solvers), yaml-cpp (core) and OpenCV (detection), so find them again and hand their targets
# and include directories on with handeye_ata's own.
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
list(APPEND handeye_ata_INCLUDE_DIRS ${OpenCV_INCLUDE_DIRS})
list(APPEND handeye_ata_LIBRARIES Ceres::ceres yaml-cpp ${OpenCV_LIBS})
