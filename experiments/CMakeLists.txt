# The `moretree` subcommands (one file each), the configuration, and the program.
add_library(more_experiments STATIC
  cli.cpp
  cmd_bench.cpp
  cmd_bench_kernels.cpp
  cmd_cases.cpp
  cmd_collect.cpp
  cmd_config.cpp
  cmd_demo.cpp
  cmd_eval.cpp
  cmd_export.cpp
  cmd_sweep.cpp
  grid.cpp
  cmd_info.cpp
  cmd_nets.cpp
  cmd_sim.cpp
  cmd_solve.cpp
  cmd_train.cpp
  cmd_robot.cpp
  replay_camera.cpp
  config.cpp
  drawing.cpp
  prediction.cpp
  eval_setup.cpp
  png_io.cpp
  reports.cpp
  solver.cpp
  study.cpp
  tables.cpp)
target_include_directories(more_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_experiments
  PUBLIC more_sim more_engine more_robot more_nets more_kernels more_image_ops more_notebooks_export
         nlohmann_json::nlohmann_json cxxopts::cxxopts spdlog::spdlog
  PRIVATE more_opencv PNG::PNG SQLite::SQLite3 ${TORCH_LIBRARIES})
target_compile_definitions(more_experiments PRIVATE MORE_VERSION="${PROJECT_VERSION}"
                           MORE_GIT_COMMIT="${MORE_GIT_COMMIT}"
                           MORE_MODELS_DIR="${PROJECT_SOURCE_DIR}/data/models")
if(MPI_C_FOUND)
  target_link_libraries(more_experiments PRIVATE MPI::MPI_C)
  target_compile_definitions(more_experiments PRIVATE MORE_HAVE_MPI)
endif()

add_executable(moretree main.cpp)
target_link_libraries(moretree PRIVATE more_experiments)
set_target_properties(moretree PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
