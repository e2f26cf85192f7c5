# The Executor interface and its simulated backend; the UR wire formats (RTDE, URScript,
# Robotiq), TCP, UR5e kinematics and the controller emulator. The UR5e + Robotiq + RGB-D
# executor, perception and calibration are next (issue 7).
add_library(more_robot STATIC sim_executor.cpp rtde_protocol.cpp robotiq_protocol.cpp tcp.cpp urscript.cpp
            ur_kinematics.cpp emulator.cpp ur_clients.cpp ur_arm.cpp camera.cpp perception.cpp scene_estimation.cpp ur_executor.cpp calibration.cpp)
target_include_directories(more_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_robot PUBLIC more_sim PRIVATE Eigen3::Eigen Threads::Threads more_opencv_calib3d nlohmann_json::nlohmann_json)
