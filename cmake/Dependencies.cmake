# Every dependency is found with find_package where its package ships a config; Bullet and
# OpenCV fall back to find_path / find_library so that a prefix of unpacked .deb files (the
# offline CUDA host, see scripts/) works too.
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(cxxopts 3 REQUIRED)
find_package(spdlog REQUIRED)

# Bullet (float build). Debian's BulletConfig.cmake gives relative paths, so resolve them.
find_package(Bullet QUIET)
find_path(MORE_BULLET_INCLUDE btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
find_library(MORE_BULLET_LINEARMATH LinearMath REQUIRED)
find_library(MORE_BULLET_COLLISION BulletCollision REQUIRED)
find_library(MORE_BULLET_DYNAMICS BulletDynamics REQUIRED)
add_library(more_bullet INTERFACE)
target_include_directories(more_bullet SYSTEM INTERFACE ${MORE_BULLET_INCLUDE})
target_link_libraries(more_bullet INTERFACE ${MORE_BULLET_DYNAMICS} ${MORE_BULLET_COLLISION}
                      ${MORE_BULLET_LINEARMATH})

# OpenCV: core, imgproc and calib3d only (Debian's imgcodecs drags in GDAL; PNG files go
# through libpng). Debian's OpenCVConfig.cmake wants every module installed, so find them
# directly. calib3d (checkerboard corners) is linked by the robot's calibration alone.
find_path(MORE_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MORE_OPENCV_CORE opencv_core REQUIRED)
find_library(MORE_OPENCV_IMGPROC opencv_imgproc REQUIRED)
add_library(more_opencv INTERFACE)
target_include_directories(more_opencv SYSTEM INTERFACE ${MORE_OPENCV_INCLUDE})
target_link_libraries(more_opencv INTERFACE ${MORE_OPENCV_IMGPROC} ${MORE_OPENCV_CORE})
find_library(MORE_OPENCV_CALIB3D opencv_calib3d REQUIRED)
add_library(more_opencv_calib3d INTERFACE)
target_link_libraries(more_opencv_calib3d INTERFACE ${MORE_OPENCV_CALIB3D} more_opencv)

find_package(PNG REQUIRED)
find_package(SQLite3 REQUIRED)  # study databases (libsqlite3-dev)
# Distributed sweeps (libopenmpi-dev): optional; without it `moretree sweep` runs in one process.
find_package(MPI QUIET COMPONENTS C)

# LibTorch: Debian's 1.13 (CPU) here, the host's 2.11 (CUDA) on the CUDA host.
find_package(Torch REQUIRED)
message(STATUS "moretree: LibTorch ${Torch_VERSION}")
