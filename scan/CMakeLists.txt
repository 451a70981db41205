# One hand scan into the rig's segment meshes (glovebake segment): placing the scan on the
# reference markers, joints, the split by nearest bone and the caps. No files. CGAL stays in
# segment_scan.cpp.
find_package(CGAL REQUIRED)
add_library(glovebake_scan STATIC segment_scan.cpp snap_cuts.cpp)
add_library(glovebake::scan ALIAS glovebake_scan)
target_link_libraries(glovebake_scan PUBLIC glovebake::core glovebake::posing
                      PRIVATE glovebake::importers CGAL::CGAL)
glovebake_defaults(glovebake_scan)
