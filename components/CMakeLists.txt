add_subdirectory(clustering)
add_subdirectory(planner)
add_subdirectory(sim)
