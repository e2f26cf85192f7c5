# The Evaluator interface, the batching server and the stand-ins now; GPN and PPN, checkpoints
# and training (issue 3) next.
add_library(more_nets STATIC torch_info.cpp grasp_oracle.cpp batching_server.cpp push_data.cpp
  grasp_data.cpp modules.cpp network.cpp rotation.cpp torch_evaluator.cpp train.cpp train_ppn.cpp train_steps.cpp kernel_inputs.cpp)
target_include_directories(more_nets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_nets PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json PUBLIC more_kernels more_image_ops Threads::Threads)
# A LibTorch built with CUDA (the CUDA host's): CUDA graphs of the forward passes.
if(TORCH_CUDA_LIBRARIES)
  target_compile_definitions(more_nets PRIVATE MORE_TORCH_CUDA)
endif()
