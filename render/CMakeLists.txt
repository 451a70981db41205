# Renders: the posed hand ray-traced through the studio camera (render_frame.h), with the passes
# a compositor works with, as multi-channel EXRs. The tracer (Embree) and the EXR encoder
# (OpenImageIO) are a module of their own, libglovebake_render.so, loaded by the first render
# (render_module.cpp), as the plot module is: no other command pays their shared libraries.
# OpenImageIO::OpenImageIO comes from plot/CMakeLists.txt (GLOBAL, its include dirs filtered).
find_package(embree 3.13 CONFIG REQUIRED)

add_library(glovebake_render_module MODULE trace_hand.cpp encode_exr.cpp plate_preview.cpp
                                           draw_sheet.cpp srgb_png.cpp)
set_target_properties(glovebake_render_module PROPERTIES OUTPUT_NAME glovebake_render
                                                         CXX_VISIBILITY_PRESET hidden)
target_link_libraries(glovebake_render_module PRIVATE glovebake::core embree
                                                      OpenImageIO::OpenImageIO)
target_link_options(glovebake_render_module PRIVATE -Wl,-Bsymbolic -Wl,--exclude-libs,ALL)
glovebake_defaults(glovebake_render_module)
install(TARGETS glovebake_render_module LIBRARY DESTINATION lib/glovebake)

# What the program links: the scene, frames and EXR files, forwarded to the module; the
# Cryptomatte IDs and header (no third-party code).
add_library(glovebake_render STATIC render_module.cpp cryptomatte.cpp)
add_library(glovebake::render ALIAS glovebake_render)
target_link_libraries(glovebake_render PUBLIC glovebake::core PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(glovebake_render PRIVATE
  GLOVEBAKE_BUILD_RENDER_MODULE="$<TARGET_FILE:glovebake_render_module>")
add_dependencies(glovebake_render glovebake_render_module)
glovebake_defaults(glovebake_render)
