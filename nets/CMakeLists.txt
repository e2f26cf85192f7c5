# GPN and PPN, the batching inference server, checkpoints and training (issue 3).
add_library(more_nets STATIC torch_info.cpp)
target_include_directories(more_nets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_nets PRIVATE ${TORCH_LIBRARIES} PUBLIC more_kernels)
