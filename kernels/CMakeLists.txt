# Batched image math with CPU references and, where CUDA is built, CUDA kernels (issue 5).
# more_kernels: what the build can see of CUDA (no torch). more_image_ops: the image operations
# on at::Tensor (image_ops.h), their CPU references and, with CUDA, the kernels.
if(MORE_WITH_CUDA)
  add_library(more_kernels STATIC device_info.cu)
  target_link_libraries(more_kernels PUBLIC CUDA::cudart_static)
  target_compile_definitions(more_kernels PUBLIC MORE_WITH_CUDA=1)
else()
  add_library(more_kernels STATIC device_info.cpp)
endif()
target_include_directories(more_kernels PUBLIC ${PROJECT_SOURCE_DIR})

set(MORE_IMAGE_OPS_SOURCES image_ops.cpp)
if(MORE_WITH_CUDA)
  list(APPEND MORE_IMAGE_OPS_SOURCES image_ops.cu)
endif()
add_library(more_image_ops STATIC ${MORE_IMAGE_OPS_SOURCES})
target_include_directories(more_image_ops PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_image_ops PRIVATE ${TORCH_LIBRARIES} PUBLIC more_kernels)
# The kernels compute the references' floats: no fused multiply-adds.
target_compile_options(more_image_ops PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--fmad=false>)
if(TORCH_CUDA_LIBRARIES)
  target_compile_definitions(more_image_ops PRIVATE MORE_TORCH_CUDA)
endif()
