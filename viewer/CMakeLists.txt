# glovebake view: a self-contained HTML page that plays a baked .glb (docs/viewer.md).
# The page (viewer/page: our HTML, CSS and JS) gets three.js from the npm package `three`,
# pinned in viewer/package-lock.json and installed by scripts/install-deps.sh (npm ci here);
# viewer/page/assemble.mjs puts both together at build time into viewer_page.inc, which
# write_viewer.cpp compiles in. Node is a build dependency for that step only.
find_program(GLOVEBAKE_NODE node)
set(GLOVEBAKE_THREE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/three)
if(NOT GLOVEBAKE_NODE OR NOT EXISTS ${GLOVEBAKE_THREE_DIR}/package.json)
  message(FATAL_ERROR "viewer: node and three.js are needed to build glovebake view: run "
                      "scripts/install-deps.sh (it installs nodejs and runs npm ci in viewer/)")
endif()

set(page ${CMAKE_CURRENT_SOURCE_DIR}/page)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.inc
  COMMAND ${GLOVEBAKE_NODE} ${page}/assemble.mjs --page ${page} --three ${GLOVEBAKE_THREE_DIR}
          --out ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.inc
          --depfile ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.d
  DEPENDS ${page}/assemble.mjs ${page}/index.html ${page}/viewer.js ${page}/viewer.css
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  DEPFILE ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.d
  COMMENT "viewer: the page with three.js inlined (viewer_page.inc)"
  VERBATIM)

# The live preview's server (live_server.cpp): cpp-httplib, Debian's libcpp-httplib-dev.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)

add_library(glovebake_viewer STATIC
  live_server.cpp
  write_viewer.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.inc
)
add_library(glovebake::viewer ALIAS glovebake_viewer)
target_include_directories(glovebake_viewer PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(glovebake_viewer
  PUBLIC glovebake::core glovebake::importers
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB Threads::Threads)
glovebake_defaults(glovebake_viewer)
