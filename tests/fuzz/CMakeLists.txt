# libFuzzer targets, one per reader (docs/fuzzing.md; `make fuzz` builds build/fuzz and runs
# them). Added with GLOVEBAKE_FUZZ=ON only (clang): glovebake_defaults() then compiles every
# library with -fsanitize=fuzzer-no-link,address,undefined, so the code under test carries the
# fuzzer's coverage instrumentation; the targets link libFuzzer's main (-fsanitize=fuzzer).
# Not registered with ctest: scripts/fuzz.sh runs them on scratch copies of corpus/<target>.
set(glovebake_fuzzers)

# glovebake_fuzzer(NAME LIBS ...): tests/fuzz/NAME.cpp, linked to the libraries it reads with.
function(glovebake_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    GLOVEBAKE_FUZZ_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
    GLOVEBAKE_PROFILES_DIR="${PROJECT_SOURCE_DIR}/profiles")
  glovebake_defaults(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(glovebake_fuzzers ${glovebake_fuzzers} ${name} PARENT_SCOPE)
endfunction()

# rig, examples, glove CSV
glovebake_fuzzer(fuzz_read_hand LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_examples LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_glove_csv LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_model LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_sensor_map LIBS glovebake::importers)
# markers: CSV, TRC, C3D
glovebake_fuzzer(fuzz_read_marker_csv LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_trc LIBS glovebake::importers)
# world placement and the studio camera: rigid-body CSV, frame transform, camera
glovebake_fuzzer(fuzz_read_root LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_c3d LIBS glovebake::importers)
# meshes, one target per format (each with its own corpus and dictionary)
glovebake_fuzzer(fuzz_read_mesh_ply LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_mesh_obj LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_mesh_stl LIBS glovebake::importers)
glovebake_fuzzer(fuzz_read_mesh_off LIBS glovebake::importers)
# capture: device profiles, report decoding, serial packet framing, the raw log
glovebake_fuzzer(fuzz_read_glove_profile LIBS glovebake::capture)
glovebake_fuzzer(fuzz_decode_report LIBS glovebake::capture)
glovebake_fuzzer(fuzz_frame_packets LIBS glovebake::capture)
glovebake_fuzzer(fuzz_read_hid_log LIBS glovebake::capture)
# glTF (read back for round-trip checks)
glovebake_fuzzer(fuzz_read_gltf_motion LIBS glovebake::importers)

add_custom_target(fuzzers DEPENDS ${glovebake_fuzzers})
