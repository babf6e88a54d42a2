# Cognitive core tests (label "core").
engram_test(test_touzet_som LABEL core SOURCES unit/test_touzet_som.cpp LIBS engram_clustering)
engram_test(test_kohonen_som LABEL core SOURCES unit/test_kohonen_som.cpp LIBS engram_clustering)
engram_test(test_bsoc LABEL core SOURCES unit/test_bsoc.cpp LIBS engram_planning)
engram_test(test_features LABEL core SOURCES unit/test_features.cpp LIBS engram_clustering)
engram_test(test_markov_chain LABEL core SOURCES unit/test_markov_chain.cpp LIBS engram_planning)
engram_test(test_planner LABEL core SOURCES unit/test_planner.cpp LIBS engram_planning)
engram_test(test_policy LABEL core SOURCES unit/test_policy.cpp LIBS engram_planning)
engram_test(test_memory_files LABEL core SOURCES unit/test_memory_files.cpp LIBS engram_planning)
