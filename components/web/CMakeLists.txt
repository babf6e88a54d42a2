# engram-web: the operator's console in a browser (cpp-httplib, nlohmann-json).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)

# The page's files as byte arrays in a generated header: no files to install
# beside the binary, nothing fetched at run time.
set(ENGRAM_WEB_ASSETS "")
foreach(asset "IndexHtml;index.html;text/html; charset=utf-8" "AppJs;app.js;text/javascript; charset=utf-8"
              "StyleCss;style.css;text/css; charset=utf-8" "FleetHtml;fleet.html;text/html; charset=utf-8")
  list(GET asset 0 name)
  list(GET asset 1 file)
  list(SUBLIST asset 2 -1 type_parts)
  list(JOIN type_parts ";" type)
  set(path ${CMAKE_CURRENT_SOURCE_DIR}/assets/${file})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
  file(READ ${path} hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(APPEND ENGRAM_WEB_ASSETS "inline constexpr unsigned char k${name}Data[] = {${bytes}};\n"
         "inline constexpr Asset k${name}{k${name}Data, sizeof(k${name}Data), \"${type}\"};\n")
endforeach()
configure_file(assets.hpp.in ${CMAKE_BINARY_DIR}/generated/engram/web/assets.hpp @ONLY)

add_library(engram_web STATIC src/web_server.cpp src/http_host.cpp src/fleet_server.cpp)
target_include_directories(engram_web PUBLIC include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(engram_web PUBLIC engram_planner_wire PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json engram_warnings)
add_executable(engram-web app/web_main.cpp)
target_link_libraries(engram-web PRIVATE engram_web engram_warnings)
