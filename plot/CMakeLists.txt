# Plots: a plain description of a figure (write_plot.h) rasterised to a PNG. The drawing
# (write_plot.cpp: our own lines, dots and bars, text and PNG by OpenImageIO) is a module of its
# own, libglovebake_plot.so, which plot_module.cpp loads when a command first draws: linking
# OpenImageIO into the program would make every command start about a second later (Debian's
# OIIO pulls in OpenCV, GDAL, ffmpeg, ...: 260 shared libraries).
#
# OpenImageIO is GLOBAL so the tests can read the PNGs back. Debian's OpenImageIOTargets.cmake
# lists /usr/include/opencv4 (OIIO was built with OpenCV) although no OIIO header needs it; CMake
# rejects a missing include directory of an imported target, so it is filtered out here rather
# than installing OpenCV's headers.
find_package(OpenImageIO CONFIG REQUIRED GLOBAL)
foreach(property INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${property})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${property} "${dirs}")
  endif()
endforeach()

# The module renders and encodes PNGs in memory; the program writes the files (plot_module.cpp).
# What it needs of core (OutputError) comes from glovebake_core, built position-independent for
# this (core/CMakeLists.txt), not compiled a second time. It exports only its two entry points:
# core's symbols stay local (--exclude-libs) and bind inside the module (-Bsymbolic).
add_library(glovebake_plot_module MODULE write_plot.cpp)
set_target_properties(glovebake_plot_module PROPERTIES OUTPUT_NAME glovebake_plot
                                                       CXX_VISIBILITY_PRESET hidden)
target_link_libraries(glovebake_plot_module PRIVATE glovebake::core OpenImageIO::OpenImageIO)
target_link_options(glovebake_plot_module PRIVATE -Wl,-Bsymbolic -Wl,--exclude-libs,ALL)
glovebake_defaults(glovebake_plot_module)
install(TARGETS glovebake_plot_module LIBRARY DESTINATION lib/glovebake)  # where plot_module.cpp looks

# What the program links: write_plot.h's functions, forwarded to the module.
add_library(glovebake_plot STATIC plot_module.cpp)
add_library(glovebake::plot ALIAS glovebake_plot)
target_link_libraries(glovebake_plot PUBLIC glovebake::core)
target_compile_definitions(glovebake_plot PRIVATE
  GLOVEBAKE_BUILD_PLOT_MODULE="$<TARGET_FILE:glovebake_plot_module>")
add_dependencies(glovebake_plot glovebake_plot_module)
glovebake_defaults(glovebake_plot)
