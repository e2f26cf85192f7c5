add_library(more_sim STATIC
  case_generator.cpp
  grasp_check.cpp
  random_push.cpp
  renderer.cpp
  scene.cpp
  shapes.cpp
  sim_pool.cpp
  state.cpp
  world.cpp)
target_include_directories(more_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_sim PUBLIC Threads::Threads PRIVATE more_bullet Eigen3::Eigen more_kernels)
