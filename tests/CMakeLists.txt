find_package(GTest REQUIRED)
include(GoogleTest)

# glovebake_test(NAME SOURCES... LIBS ...): one executable per test group, discovered by ctest.
# Tests run in the build tree; GLOVEBAKE_TEST_DATA is tests/data (public files, tests/data/SOURCES.md).
function(glovebake_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    GLOVEBAKE_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    GLOVEBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLOVEBAKE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  glovebake_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

glovebake_test(importers_tests
  SOURCES
    # rig, examples, glove CSV
    importers/read_glove_csv_test.cpp
    importers/glove_csv_forms_test.cpp
    importers/model_file_test.cpp
    importers/model_file_weights_test.cpp
    importers/read_hand_test.cpp
    importers/read_marker_map_test.cpp importers/read_sensor_map_test.cpp
    # markers: TRC, CSV, C3D
    importers/read_c3d_test.cpp
    importers/read_marker_csv_test.cpp
    importers/read_trc_test.cpp
    importers/read_root_test.cpp
    importers/read_camera_test.cpp
    # meshes
    importers/check_mesh_test.cpp
    importers/read_mesh_test.cpp
  LIBS glovebake::importers glovebake::exporter)

# posing
glovebake_test(posing_tests
  SOURCES
    posing/calibrate_test.cpp
    posing/coverage_test.cpp
    posing/complete_test.cpp
    posing/example_transforms_test.cpp
    posing/pose_test.cpp
    posing/register_points_test.cpp
    posing/detect_negatives_test.cpp posing/fit_kinematic_test.cpp posing/select_completion_test.cpp
    posing/markley_test.cpp
    posing/fit_coupled_test.cpp
    posing/track_root_test.cpp
    posing/joint_centres_test.cpp
    posing/numeric_edges_test.cpp
  LIBS glovebake::posing glovebake::evaluation)  # select_completion_test measures by evaluate()

# exporter
glovebake_test(exporter_tests
  SOURCES
    exporter/estimate_pivots_test.cpp
    exporter/external_tools_test.cpp
    exporter/read_gltf_motion_test.cpp
    exporter/write_gltf_test.cpp
    exporter/write_gltf_streamed_test.cpp
    exporter/validate_gltf_test.cpp
    exporter/gltf_camera_test.cpp
    # markers and meshes: written, read back
    exporter/write_markers_test.cpp
    exporter/write_mesh_test.cpp
  LIBS glovebake::exporter glovebake::importers nlohmann_json::nlohmann_json)
# Blender's importer decodes Draco through this library (BLENDER_EXTERN_DRACO_LIBRARY_PATH).
add_dependencies(exporter_tests glovebake_blender_draco)
target_compile_definitions(exporter_tests PRIVATE
  GLOVEBAKE_BLENDER_DRACO="$<TARGET_FILE:glovebake_blender_draco>")

# plot: the PNGs read back with OpenImageIO (the test links it; the program never does)
glovebake_test(plot_tests
  SOURCES plot/write_plot_test.cpp
  LIBS glovebake::plot OpenImageIO::OpenImageIO)

# samples
glovebake_test(samples_tests
  SOURCES
    samples/sample_hand_test.cpp
    samples/hand_design_test.cpp
    samples/fused_scan_test.cpp
  LIBS glovebake::samples)

# scan: glovebake segment's split of the sample's fused scan
glovebake_test(scan_tests
  SOURCES scan/segment_scan_test.cpp
  LIBS glovebake::scan glovebake::samples)

# evaluation
glovebake_test(evaluation_tests
  SOURCES
    evaluation/completion_curves_test.cpp
    evaluation/dense_error_test.cpp
    evaluation/error_summary_test.cpp
    evaluation/evaluate_test.cpp
    evaluation/fidelity_test.cpp
    evaluation/hand_family_test.cpp
    evaluation/plan_examples_test.cpp
    evaluation/spread_truth_test.cpp
    evaluation/point_joint_model_test.cpp
    evaluation/table1_test.cpp
  LIBS glovebake::evaluation glovebake::importers)
# GCC 12 at exactly -O1 with -fsanitize=address,undefined (make test-asan) gives
# Table1.NoiseFreeExamplesAreReproducedByIdwAtTheirOwnGloveVectors a garbage rig size and no
# sanitizer report; -O0, -O2, either sanitizer alone, valgrind on the normal build and an added
# print all pass. That file alone is compiled without optimisation there.
if(GLOVEBAKE_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(evaluation/table1_test.cpp PROPERTIES COMPILE_OPTIONS -O0)
endif()

# libFuzzer targets for every reader (clang, GLOVEBAKE_FUZZ=ON: make fuzz, docs/fuzzing.md).
if(GLOVEBAKE_FUZZ)
  add_subdirectory(fuzz)
endif()

# animation
glovebake_test(animation_tests
  SOURCES animation/resample_test.cpp animation/take_rate_test.cpp
    # stream repair, smoothing, trim / re-zero, keyframe reduction
    animation/repair_test.cpp
    animation/smooth_test.cpp
    animation/trim_rezero_test.cpp
    animation/process_take_test.cpp
    animation/reduce_keys_test.cpp
    animation/sample_root_test.cpp
  LIBS glovebake::animation glovebake::samples)

# cli: the program end to end
glovebake_test(cli_tests
  SOURCES cli/cli_test.cpp cli/bake_test.cpp cli/batch_test.cpp cli/world_test.cpp
    cli/plots_test.cpp cli/output_faults_test.cpp cli/first_hour_test.cpp cli/conventions_test.cpp
    cli/take_inputs_test.cpp cli/blender_script_test.cpp cli/readme_tour_test.cpp
    cli/farm_test.cpp cli/render_cli_test.cpp cli/examples_test.cpp cli/rig_test.cpp
    cli/plan_test.cpp cli/segment_test.cpp
  LIBS glovebake::importers glovebake::posing glovebake::exporter nlohmann_json::nlohmann_json
       OpenImageIO::OpenImageIO)
add_dependencies(cli_tests glovebake)
target_compile_definitions(cli_tests PRIVATE GLOVEBAKE_PROGRAM="$<TARGET_FILE:glovebake>")
# bake_test: Blender decodes Draco through the exporter's libextern_draco.so.
add_dependencies(cli_tests glovebake_blender_draco)
target_compile_definitions(cli_tests PRIVATE GLOVEBAKE_BLENDER_DRACO="$<TARGET_FILE:glovebake_blender_draco>")

# capture
glovebake_test(capture_tests
  SOURCES
    capture/capture_take_test.cpp
    capture/decode_report_test.cpp
    capture/devices_cli_test.cpp
    capture/glove_profile_test.cpp
    capture/hid_log_test.cpp
    capture/packet_framer_test.cpp
    capture/serial_capture_test.cpp
  LIBS glovebake::capture)
# devices_cli_test runs the real program (hidapi enumeration, errors before files).
add_dependencies(capture_tests glovebake)
target_compile_definitions(capture_tests PRIVATE GLOVEBAKE_CLI="$<TARGET_FILE:glovebake>")

# The repository stands alone: nothing refers outside the checkout; tests/data is catalogued.
add_test(NAME Repository.StandsAlone COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-standalone.sh)
# The tree stays formatted (make format).
add_test(NAME Repository.Formatted COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
# The refactoring guard's bounds (compare_baseline.sh --bound) pass rounding and fail the rest.
add_test(NAME CompareOutputs.JudgesEveryKindWithinItsBounds
         COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/bench/compare_outputs_test.py)

# core: atomic output files, output checks, interrupt clean-up, node-local TRS
glovebake_test(core_tests
  SOURCES core/atomic_file_test.cpp core/input_file_test.cpp core/node_local_test.cpp
          core/shell_words_test.cpp
  LIBS glovebake::core)

# bake: the pipeline as a library
glovebake_test(bake_tests
  SOURCES bake/bake_takes_test.cpp bake/collect_examples_test.cpp bake/frame_tables_test.cpp
          bake/live_preview_test.cpp
  LIBS glovebake::bake glovebake::importers glovebake::samples nlohmann_json::nlohmann_json)

# viewer: glovebake view's page in headless chromium (tests/external/view_check.mjs,
# puppeteer-core), screenshots read back with OpenImageIO
glovebake_test(viewer_tests
  SOURCES viewer/view_test.cpp
  LIBS glovebake::importers glovebake::capture nlohmann_json::nlohmann_json
       OpenImageIO::OpenImageIO)
add_dependencies(viewer_tests glovebake)
glovebake_test(live_server_tests
  SOURCES viewer/live_server_test.cpp
  LIBS glovebake::viewer)
target_compile_definitions(viewer_tests PRIVATE GLOVEBAKE_PROGRAM="$<TARGET_FILE:glovebake>")

# render: the ray tracer against known answers, the EXRs read back with OpenImageIO
glovebake_test(render_tests
  SOURCES render/render_test.cpp
  LIBS glovebake::render OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
