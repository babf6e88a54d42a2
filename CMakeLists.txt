cmake_minimum_required(VERSION 3.25)
project(engram VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(ENGRAM_WERROR "Treat warnings as errors" OFF)
option(ENGRAM_RUNTIME_ONLY "Build only the runtime and its tests (sanitizer builds)" OFF)
option(ENGRAM_SIM_DRIVERS "The sim camera source and sim actuator driver in engram-camera and engram-actuator (off: a robot build, no simulator in them)" ON)
option(ENGRAM_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; everything with ASan+UBSan)" OFF)
set(ENGRAM_SANITIZE "" CACHE STRING "Sanitizer build: '' | address (ASan+UBSan) | thread (TSan)")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)  # DDS Security: checks certificates and signed documents before Fast DDS reads them
find_program(FASTDDSGEN fastddsgen REQUIRED)

# Warnings for our own code (generated code gets none, see idl/).
add_library(engram_warnings INTERFACE)
target_compile_options(engram_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wconversion -Wno-sign-conversion)
if(ENGRAM_WERROR)
  target_compile_options(engram_warnings INTERFACE -Werror)
endif()

if(ENGRAM_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(ENGRAM_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT ENGRAM_SANITIZE STREQUAL "")
  message(FATAL_ERROR "ENGRAM_SANITIZE must be '', address or thread")
endif()

if(ENGRAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ENGRAM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

set(ENGRAM_SOURCE_DIR ${CMAKE_SOURCE_DIR})
include(GNUInstallDirs)
set(ENGRAM_DATA_DIR ${CMAKE_INSTALL_FULL_DATADIR}/engram)
configure_file(runtime/version.hpp.in ${CMAKE_BINARY_DIR}/generated/engram/version.hpp @ONLY)

enable_testing()
add_subdirectory(idl)
add_subdirectory(runtime)
if(NOT ENGRAM_RUNTIME_ONLY)
  add_subdirectory(components)
endif()
add_subdirectory(tests)
if(ENGRAM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Installing: the programs, and the files they read by default (component
# configs, DDS profiles, worlds) under PREFIX/share/engram, where installed
# binaries look for them (rt::data_file: ENGRAM_CONFIG_DIR, the source tree
# they were built from, then PREFIX/share/engram).
if(NOT ENGRAM_RUNTIME_ONLY AND NOT ENGRAM_FUZZ)
  install(TARGETS engram-camera engram-clustering engram-planner engram-actuator engram-console engram-launch
                  engram-eval engram-demo-operator engram-web engram-record engram-ros2-bridge
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/engram/config)
  install(PROGRAMS deploy/make-certs.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/engram)
  install(FILES README.md docs/architecture.md docs/architecture.svg docs/config.md docs/extending.md docs/web-console.png DESTINATION ${CMAKE_INSTALL_DOCDIR})  # the user's guide; the notebooks stay in the source tree
  # systemd units (engram-robot.target, engram-operator.target, a service per
  # component), made at install time so that they name the installed paths.
  install(FILES deploy/systemd/engram-robot.target deploy/systemd/engram-operator.target DESTINATION lib/systemd/system)
  install(FILES deploy/systemd/engram.env.example DESTINATION ${CMAKE_INSTALL_DATADIR}/engram)
  install(CODE "
    set(ENGRAM_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
    set(ENGRAM_DATADIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/engram\")
    foreach(u camera clustering planner actuator web)
      configure_file(\"${CMAKE_SOURCE_DIR}/deploy/systemd/engram-\${u}.service.in\"
                     \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/engram-\${u}.service\" @ONLY)
      message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/engram-\${u}.service\")
    endforeach()")
  # cpack -G DEB (in the build folder): a Debian package whose dependencies
  # dpkg-shlibdeps reads off the binaries.
  set(CPACK_PACKAGE_NAME engram)
  set(CPACK_PACKAGE_VENDOR engram)
  set(CPACK_PACKAGE_CONTACT "engram developers <engram@localhost>")
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "real-time robot middleware: a camera robot that learns places and plans to a goal image")
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  # The package installs where the binaries look for their data (configure
  # with -DCMAKE_INSTALL_PREFIX=/usr for a system package).
  set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_SECTION science)
  set(CPACK_STRIP_FILES ON)
  include(CPack)
endif()

# The layering, checked at configure time: the clustering, planner and
# simulator libraries (and the real-time core under them) must never reach
# Fast DDS, directly or through what they link.
function(engram_links_of target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      list(APPEND seen ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(libs ${t} INTERFACE_LINK_LIBRARIES)
    get_target_property(type ${t} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(more ${t} LINK_LIBRARIES)
      if(more)
        list(APPEND libs ${more})
      endif()
    endif()
    foreach(l IN LISTS libs)
      if(l AND NOT l MATCHES "^\\$<")
        list(APPEND todo ${l})
      endif()
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()
foreach(lib engram_rt_core engram_clustering engram_map engram_planning engram_actuation engram_camera engram_sim engram_eval
    engram_camera_sim engram_actuator_sim)
  engram_links_of(${lib} deps)
  foreach(forbidden engram_runtime engram_msgs fastrtps fastcdr)
    if(forbidden IN_LIST deps)
      message(FATAL_ERROR "${lib} links ${forbidden}: the core libraries must not depend on Fast DDS")
    endif()
  endforeach()
endforeach()
