# The Executor interface and its simulated backend now; the UR5e + Robotiq + RGB-D backends,
# perception, calibration and the emulator next (issue 7).
add_library(more_robot STATIC sim_executor.cpp)
target_include_directories(more_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_robot PUBLIC more_sim)
