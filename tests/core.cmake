# Cognitive core tests (label "core").
engram_test(test_touzet_som LABEL core SOURCES unit/test_touzet_som.cpp LIBS engram_clustering)
engram_test(test_kohonen_som LABEL core SOURCES unit/test_kohonen_som.cpp LIBS engram_clustering)
engram_test(test_bsoc LABEL core SOURCES unit/test_bsoc.cpp LIBS engram_planning)
engram_test(test_features LABEL core SOURCES unit/test_features.cpp LIBS engram_clustering)
engram_test(test_whitener LABEL core SOURCES unit/test_whitener.cpp unit/alloc_counter.cpp LIBS engram_clustering)
engram_test(test_markov_chain LABEL core SOURCES unit/test_markov_chain.cpp LIBS engram_planning)
engram_test(test_planner LABEL core SOURCES unit/test_planner.cpp LIBS engram_planning)
engram_test(test_policy LABEL core SOURCES unit/test_policy.cpp LIBS engram_planning)
engram_test(test_memory_files LABEL core SOURCES unit/test_memory_files.cpp LIBS engram_planning)
engram_test(test_ros2_bridge LABEL core SOURCES unit/test_ros2_bridge.cpp LIBS engram_ros2)
engram_test(test_odometry_drive LABEL core SOURCES unit/test_odometry_drive.cpp unit/alloc_counter.cpp LIBS engram_ros2)
engram_test(test_sim LABEL sim SOURCES unit/test_sim.cpp LIBS engram_sim)
engram_test(test_eval LABEL sim SOURCES unit/test_eval.cpp LIBS engram_eval TIMEOUT 300)
engram_test(test_planner_file LABEL core SOURCES unit/test_planner_file.cpp LIBS engram_planning)
engram_test(test_planner_inputs LABEL core SOURCES unit/test_planner_inputs.cpp unit/alloc_counter.cpp LIBS engram_planning)
engram_test(test_components LABEL components SOURCES integration/test_components.cpp LIBS engram_runtime TIMEOUT 120)
target_compile_definitions(test_components PRIVATE ENGRAM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(test_components engram-camera engram-clustering engram-planner engram-actuator engram-console engram-eval)
# A test that runs a script of tests/integration against the built programs
# (bash SCRIPT BIN_DIR SOURCE_DIR [ARGS...]), alone: each starts a pipeline.
function(engram_script_test name script labels timeout)
  add_test(NAME ${name} COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/${script} ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${timeout} RUN_SERIAL TRUE)
endfunction()

engram_script_test(pipeline_five_processes test_pipeline.sh "components;integration" 120)
engram_test(test_decision_cycle LABEL core SOURCES unit/test_decision_cycle.cpp unit/alloc_counter.cpp LIBS engram_planning)
engram_test(test_actuation LABEL core SOURCES unit/test_actuation.cpp unit/alloc_counter.cpp LIBS engram_actuator_drivers engram_actuator_sim)
engram_test(test_extensions LABEL components SOURCES unit/test_extensions.cpp
            LIBS engram_clustering engram_camera_sources engram_actuator_drivers engram_planner_wire)
engram_test(test_messages LABEL components SOURCES unit/test_messages.cpp LIBS engram_planner_wire)
engram_script_test(faults_pipeline test_faults.sh "components;faults;integration" 180)
engram_script_test(link_healing test_link_healing.sh "components;faults;integration" 180)
engram_script_test(restart_keeps_goal test_restart_goal.sh "components;faults;integration" 180)
add_dependencies(test_components engram-test-hostile engram-test-intruder engram-demo-operator engram-launch engram-record engram-ros2-bridge engram-web)

# DDS Security against the running pipeline: an intruder, an ungranted identity, broken files.
engram_script_test(security_pipeline test_security.sh "components;security;integration" 360)

# Two robots on one domain: neither reads the other's topics, a console moves
# the robot it names; without and with DDS Security.
engram_script_test(fleet_two_robots test_fleet.sh "components;fleet;integration" 180)
add_test(NAME fleet_two_robots_secure
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/test_fleet.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR} --secure)
set_tests_properties(fleet_two_robots_secure PROPERTIES LABELS "components;fleet;security;integration" TIMEOUT 300 RUN_SERIAL TRUE
                     SKIP_RETURN_CODE 77)

engram_script_test(fleet_map_copy test_map_copy.sh "components;fleet;integration" 180)

# Robot and laptop in two network namespaces, secure, with a link cut (root; skipped otherwise).
add_test(NAME two_hosts
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/test_two_hosts.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(two_hosts PROPERTIES LABELS "components;two_hosts;integration" TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# engram-record: MCAP files read back by @mcap/core under Node (skipped without node).
add_test(NAME record_mcap
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/record/test_record.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(record_mcap PROPERTIES LABELS "components;record" TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# engram-web's HTTP layer (cpp-httplib's client, in process) and, in a real browser, the page.
engram_test(test_web ONE_AT_A_TIME LABEL web SOURCES integration/test_web.cpp LIBS engram_web PkgConfig::HTTPLIB)
add_test(NAME web_browser
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/web/test_web.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(web_browser PROPERTIES LABELS "components;web" TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
add_test(NAME web_fleet_browser
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/web/test_fleet_web.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(web_fleet_browser PROPERTIES LABELS "components;web;fleet" TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# The robot's binaries carry no evaluator or demo operator (nor, with
# ENGRAM_SIM_DRIVERS off, any simulator).
add_test(NAME robot_binaries COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/test_robot_binaries.sh
         ${CMAKE_BINARY_DIR}/bin $<IF:$<BOOL:${ENGRAM_SIM_DRIVERS}>,ON,OFF>)
set_tests_properties(robot_binaries PROPERTIES LABELS "install;integration" TIMEOUT 60)

# docs/config.md is generated from the programs' --help-keys; the test
# fails when it is out of date (the reference is of the default build).
set(engram_programs engram-camera engram-clustering engram-planner engram-actuator engram-web engram-ros2-bridge
    engram-eval engram-demo-operator)
add_custom_target(config_reference
  COMMAND bash ${CMAKE_SOURCE_DIR}/deploy/config-reference.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}/docs/config.md
  DEPENDS ${engram_programs} COMMENT "Writing docs/config.md from the programs' --help-keys" VERBATIM)
if(ENGRAM_SIM_DRIVERS)
  add_test(NAME config_reference COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/test_config_reference.sh
           ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
  set_tests_properties(config_reference PROPERTIES LABELS "install;integration" TIMEOUT 60)
endif()

# docs/architecture.dot (and its SVG) are drawn from topics.hpp by
# engram-topology, which also checks the declarations against the sources.
find_program(ENGRAM_DOT dot)
if(ENGRAM_DOT)
  add_custom_target(architecture
    COMMAND engram-topology --dot > ${CMAKE_SOURCE_DIR}/docs/architecture.dot
    COMMAND ${ENGRAM_DOT} -Tsvg ${CMAKE_SOURCE_DIR}/docs/architecture.dot -o ${CMAKE_SOURCE_DIR}/docs/architecture.svg
    DEPENDS engram-topology COMMENT "Drawing docs/architecture.dot and .svg from topics.hpp")
endif()
add_test(NAME architecture COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/test_architecture.sh
         ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(architecture PROPERTIES LABELS "install;integration" TIMEOUT 60)

# No folder depends on another in both directions (from their includes).
add_test(NAME layering COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/test_layering.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS "install;integration" TIMEOUT 60)

# cmake --install: installed binaries find their files under PREFIX/share/engram.
add_test(NAME install_tree COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/test_install.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_tree PROPERTIES LABELS "install;integration" TIMEOUT 120)
target_compile_definitions(test_actuation PRIVATE ENGRAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
engram_test(test_camera LABEL sim SOURCES unit/test_camera.cpp unit/alloc_counter.cpp LIBS engram_camera_sources engram_camera_sim)
target_compile_definitions(test_camera PRIVATE ENGRAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
engram_test(test_memory_sync LABEL core SOURCES unit/test_memory_sync.cpp unit/alloc_counter.cpp LIBS engram_planning)
engram_test(test_memory_service LABEL core SOURCES unit/test_memory_service.cpp unit/alloc_counter.cpp LIBS engram_clustering)
engram_test(test_override_gate LABEL core SOURCES unit/test_override_gate.cpp LIBS engram_planning)
engram_test(test_experience_map LABEL core SOURCES unit/test_experience_map.cpp unit/alloc_counter.cpp LIBS engram_map)
engram_test(test_motion_grid LABEL core SOURCES unit/test_motion_grid.cpp unit/alloc_counter.cpp LIBS engram_map)

# A short chaos run: faults at random (kill -9, SIGSTOP, a hang past the
# watchdog, malformed samples) while the demo operator explores and gives goals.
add_test(NAME chaos_short COMMAND bash ${CMAKE_SOURCE_DIR}/tests/integration/test_chaos.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(chaos_short PROPERTIES LABELS "components;chaos;integration" TIMEOUT 300 RUN_SERIAL TRUE)
