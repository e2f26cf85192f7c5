# Push sampling, the search tree, plain MCTS, MORE, the PPN policy, episodes (issue 4).
add_library(more_engine INTERFACE)
target_link_libraries(more_engine INTERFACE more_sim more_nets)
