cmake_minimum_required(VERSION 3.22)
project(moretree LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# CUDA is optional: AUTO builds the .cu files when nvcc is found.
set(MORE_CUDA AUTO CACHE STRING "Build the CUDA kernels: AUTO, ON or OFF")
set_property(CACHE MORE_CUDA PROPERTY STRINGS AUTO ON OFF)
option(MORE_BUILD_TESTS "Build the GoogleTest suite" ON)

set(MORE_WITH_CUDA OFF)
if(NOT MORE_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  if(NOT CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)  # H100 / H200
    endif()
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    set(MORE_WITH_CUDA ON)
  elseif(MORE_CUDA STREQUAL "ON")
    message(FATAL_ERROR "MORE_CUDA=ON but no CUDA compiler was found")
  endif()
endif()
message(STATUS "moretree: CUDA kernels ${MORE_WITH_CUDA}")

include(cmake/Dependencies.cmake)

add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)

# Version and commit, for the run records.
# (-DMORE_GIT_COMMIT=... where the tree travels without .git, e.g. to a CUDA host.)
if(NOT MORE_GIT_COMMIT)
  execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE MORE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT MORE_GIT_COMMIT)
  set(MORE_GIT_COMMIT unknown)
endif()

# Libraries, bottom layer first.
add_subdirectory(kernels)
add_subdirectory(sim)
add_subdirectory(nets)
add_subdirectory(robot)
add_subdirectory(engine)
add_subdirectory(notebooks_export)
add_subdirectory(experiments)

if(MORE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
