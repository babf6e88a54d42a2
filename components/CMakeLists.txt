add_subdirectory(clustering)
add_subdirectory(planner)
