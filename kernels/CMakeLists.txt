# Batched image math with CPU references and, where CUDA is built, CUDA kernels (issue 5).
if(MORE_WITH_CUDA)
  add_library(more_kernels STATIC device_info.cu)
  target_link_libraries(more_kernels PUBLIC CUDA::cudart_static)
  target_compile_definitions(more_kernels PUBLIC MORE_WITH_CUDA=1)
else()
  add_library(more_kernels STATIC device_info.cpp)
endif()
target_include_directories(more_kernels PUBLIC ${PROJECT_SOURCE_DIR})
