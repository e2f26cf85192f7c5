# Push sampling, the transition cache, the search tree, plain MCTS and MORE (one loop), the PPN
# policy, parallel tree threads with virtual loss, and episodes.
add_library(more_engine STATIC
  episode.cpp
  planner.cpp
  push_sampler.cpp
  recording.cpp
  search.cpp
  transition_cache.cpp
  tree.cpp)
target_include_directories(more_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_engine PUBLIC more_sim more_nets more_robot Threads::Threads PRIVATE more_opencv)
