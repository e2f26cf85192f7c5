# The Executor interface, its simulated backend and the RTDE wire format now; the UR5e +
# Robotiq + RGB-D backends, perception, calibration and the emulator next (issue 7).
add_library(more_robot STATIC sim_executor.cpp rtde_protocol.cpp robotiq_protocol.cpp)
target_include_directories(more_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_robot PUBLIC more_sim)
