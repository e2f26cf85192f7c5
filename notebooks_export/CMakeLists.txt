# Figures (gnuplot) and Jupyter notebooks made from tables of numbers (issue 6); the study
# commands that feed them are in experiments/cmd_export.cpp.
add_library(more_notebooks_export STATIC export.cpp)
target_include_directories(more_notebooks_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(more_notebooks_export PUBLIC nlohmann_json::nlohmann_json)
