# The Executor interface and its simulated backend; the UR wire formats (RTDE, URScript,
# Robotiq), TCP, UR5e kinematics and the controller emulator. The UR5e + Robotiq + RGB-D
# executor, perception, calibration, and the RealSense camera where librealsense2 is installed.
add_library(more_robot STATIC sim_executor.cpp rtde_protocol.cpp robotiq_protocol.cpp tcp.cpp urscript.cpp
            ur_kinematics.cpp emulator.cpp ur_clients.cpp ur_arm.cpp camera.cpp perception.cpp scene_estimation.cpp ur_executor.cpp calibration.cpp realsense_camera.cpp)
target_include_directories(more_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_robot PUBLIC more_sim PRIVATE Eigen3::Eigen Threads::Threads more_opencv_calib3d nlohmann_json::nlohmann_json)

# librealsense2 is optional (not in Debian 12): with it the D455 camera is built.
option(MORE_REQUIRE_REALSENSE "fail the configuration when librealsense2 is not found" OFF)
find_package(realsense2 QUIET)
if(realsense2_FOUND)
  target_compile_definitions(more_robot PRIVATE MORE_HAVE_REALSENSE)
  target_link_libraries(more_robot PRIVATE realsense2::realsense2)
  message(STATUS "RealSense: librealsense2 ${realsense2_VERSION} found, the D455 camera is built")
elseif(MORE_REQUIRE_REALSENSE)
  message(FATAL_ERROR "RealSense: librealsense2 not found (MORE_REQUIRE_REALSENSE is on); set realsense2_DIR")
else()
  message(STATUS "RealSense: librealsense2 not found; robot run needs --emulator (or a replay camera)")
endif()
