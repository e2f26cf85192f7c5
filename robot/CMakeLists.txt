# The Executor interface, the UR5e + Robotiq + RGB-D backends, perception, emulator (issue 7).
add_library(more_robot INTERFACE)
target_link_libraries(more_robot INTERFACE more_sim)
