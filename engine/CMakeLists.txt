# Push sampling and the transition cache now; the search tree, plain MCTS, MORE, the PPN policy and episodes (issue 4).
add_library(more_engine STATIC push_sampler.cpp transition_cache.cpp)
target_include_directories(more_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_engine PUBLIC more_sim more_nets PRIVATE more_opencv)
