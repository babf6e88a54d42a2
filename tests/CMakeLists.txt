include(GoogleTest)

# Runtime tests: label "runtime" (lock-free code, loop, config, launcher) or
# "runtime_dds" (tests that create DDS participants). ctest -L is a regular
# expression: -L runtime runs both (the ASan build), -L runtime -LE dds only
# the first (the TSan build: Fast DDS is not built with TSan).
#
# ONE_AT_A_TIME: ctest runs each discovered test as its own process, two at a
# time (-j2). Tests of one binary that share a DDS domain would then see each
# other's writers and readers: a reader matched to the other process's
# writer, a sample sent to the other process's reader and lost. Such a
# binary's tests take a lock named after it, so they run one after another.
#
# Every test carries its folder's name as a label too (unit, integration,
# web, record, ros2): ctest -L unit runs what needs no process or network.
function(engram_test name)
  cmake_parse_arguments(T "ONE_AT_A_TIME" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  list(GET T_SOURCES 0 first)
  get_filename_component(folder ${first} DIRECTORY)
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock engram_warnings)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set(lock)
  if(T_ONE_AT_A_TIME)
    set(lock RESOURCE_LOCK ${name})
  endif()
  gtest_discover_tests(${name} TEST_LIST ${name}_TESTS PROPERTIES LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT} ${lock}
                       DISCOVERY_TIMEOUT 60)
  # A second label through the test list: gtest_discover_tests flattens a
  # list given in PROPERTIES (LABELS a;b would become LABELS a b).
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake
       "foreach(t IN LISTS ${name}_TESTS)\n  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${T_LABEL};${folder}\")\nendforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
endfunction()

engram_test(test_spsc_queue LABEL runtime SOURCES unit/test_spsc_queue.cpp LIBS engram_rt_core)
engram_test(test_mailbox LABEL runtime SOURCES unit/test_mailbox.cpp LIBS engram_rt_core)
engram_test(test_periodic_loop LABEL runtime SOURCES unit/test_periodic_loop.cpp LIBS engram_rt_core)
engram_test(test_histogram LABEL runtime SOURCES unit/test_histogram.cpp LIBS engram_rt_core)
engram_test(test_config LABEL runtime SOURCES unit/test_config.cpp LIBS engram_rt_core)
engram_test(test_link_judge LABEL runtime SOURCES unit/test_link_judge.cpp LIBS engram_runtime)
engram_test(test_config_binary LABEL runtime_dds SOURCES unit/test_config_binary.cpp LIBS engram_runtime)
engram_test(test_dds ONE_AT_A_TIME LABEL runtime_dds SOURCES integration/test_dds.cpp LIBS engram_runtime)
engram_test(test_launch LABEL runtime SOURCES integration/test_launch.cpp LIBS engram_runtime)
target_compile_definitions(test_launch PRIVATE ENGRAM_LAUNCH_BIN="$<TARGET_FILE:engram-launch>"
                                               ENGRAM_TEST_COMPONENT_BIN="$<TARGET_FILE:engram-test-component>")
target_compile_definitions(test_config_binary PRIVATE ENGRAM_TEST_COMPONENT_BIN="$<TARGET_FILE:engram-test-component>")
add_dependencies(test_launch engram-launch)
engram_test(test_service_notify LABEL runtime_dds SOURCES integration/test_service_notify.cpp LIBS engram_runtime)
target_compile_definitions(test_service_notify PRIVATE ENGRAM_TEST_COMPONENT_BIN="$<TARGET_FILE:engram-test-component>")

# A minimal component used by the config and launch tests: exercises run_component.
add_executable(engram-test-component integration/test_component_main.cpp)
target_link_libraries(engram-test-component PRIVATE engram_runtime engram_warnings)
add_dependencies(test_config_binary engram-test-component)
add_dependencies(test_service_notify engram-test-component)
add_dependencies(test_launch engram-test-component)

if(NOT ENGRAM_RUNTIME_ONLY)
  include(core.cmake)  # not optional: its tests must never vanish silently
  add_subdirectory(bench)
  add_subdirectory(ros2)
  # Someone on the robot's network (with or without an identity), for the
  # security and ROS 2 tests.
  add_executable(engram-test-intruder integration/test_intruder_main.cpp integration/test_intruder.cpp)
  target_link_libraries(engram-test-intruder PRIVATE engram_planner_wire engram_warnings)
endif()

# Writes impossible and damaged samples for the fault-injection test.
add_executable(engram-test-hostile integration/test_hostile_main.cpp)
target_link_libraries(engram-test-hostile PRIVATE engram_runtime engram_warnings)

