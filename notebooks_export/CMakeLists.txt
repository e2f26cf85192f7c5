# Notebooks, figures and tables made from stored results (issue 6).
add_library(more_notebooks_export INTERFACE)
