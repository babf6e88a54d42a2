# The memory of actions and the decisions: Markov chain, Dijkstra, policy. No DDS.
add_library(engram_planning STATIC
  src/action.cpp
  src/belief.cpp
  src/chain_rollback.cpp
  src/consolidation.cpp
  src/decision_cycle.cpp
  src/markov_chain.cpp
  src/memory_sync.cpp
  src/override_gate.cpp
  src/planner.cpp
  src/planner_config.cpp
  src/planner_files.cpp
  src/policy.cpp)
target_include_directories(engram_planning PUBLIC include)
target_link_libraries(engram_planning PUBLIC engram_clustering engram_map engram_rt_core PRIVATE engram_warnings)

# The planner's types on the wire (engram/planner/wire.hpp), for the programs
# that speak both: over the topic types' helpers (components/common).
add_library(engram_planner_wire INTERFACE)
target_include_directories(engram_planner_wire INTERFACE wire/include)
target_link_libraries(engram_planner_wire INTERFACE engram_planning engram_components)
