# SPDX-License-Identifier: GPL-3.0-or-later
include(GoogleTest)

# Shared test main (FP traps in Debug) and support code (temp dirs, shapes).
add_library(salient_test_main STATIC
  support/test_main.cpp
  support/temp_dir.cpp
)
target_include_directories(salient_test_main PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(salient_test_main PUBLIC GTest::gtest salient::core)
target_compile_definitions(salient_test_main PUBLIC
  SALIENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
salient_set_warnings(salient_test_main)

salient_add_test(core
  SOURCES
    core/error_test.cpp
    core/atomic_file_test.cpp
  LIBS salient::core
)

salient_add_test(mesh
  SOURCES
    mesh/triangle_mesh_test.cpp
    mesh/io_off_test.cpp
    mesh/io_obj_test.cpp
    mesh/io_ply_test.cpp
    mesh/io_stl_test.cpp
    mesh/io_seg_test.cpp
    mesh/io_roundtrip_test.cpp
    mesh/bad_input_test.cpp
    mesh/topology_test.cpp
    mesh/dual_graph_test.cpp
    mesh/geodesics_test.cpp
    mesh/statistics_test.cpp
  LIBS salient::mesh salient::shapes TBB::tbb
)

salient_add_test(shapes
  SOURCES
    shapes/shapes_test.cpp
  LIBS salient::shapes salient::mesh TBB::tbb
)

salient_add_test(salience
  SOURCES
    salience/protrusion_test.cpp
    salience/representatives_test.cpp
    salience/boundary_strength_test.cpp
  LIBS salient::salience salient::shapes salient::mesh TBB::tbb
)

salient_add_test(decompose
  SOURCES
    decompose/locales_test.cpp
    decompose/haar_search_test.cpp
    decompose/min_cut_test.cpp
    decompose/segmentation_metrics_test.cpp
    decompose/sdf_baseline_test.cpp
    decompose/part_salience_test.cpp
    decompose/katz_tal_test.cpp
    decompose/decomposition_test.cpp
  LIBS salient::decompose salient::salience salient::shapes salient::mesh TBB::tbb
)

salient_add_test(watermark
  SOURCES
    watermark/key_test.cpp
    watermark/pattern_test.cpp
    watermark/location_index_test.cpp
    watermark/local_parameterization_test.cpp
    watermark/embed_test.cpp
    watermark/verify_test.cpp
    watermark/attacks_test.cpp
    watermark/mesh_id_test.cpp
    watermark/lut_recovery_test.cpp
    watermark/yeo_yeung_test.cpp
    watermark/metrics_test.cpp
  LIBS salient::watermark salient::shapes salient::mesh TBB::tbb PNG::PNG
)

salient_add_test(retrieval
  SOURCES
    retrieval/sphere_map_test.cpp
    retrieval/icosphere_test.cpp
    retrieval/descriptors_test.cpp
    retrieval/similarity_test.cpp
    retrieval/overlap_bound_test.cpp
    retrieval/d2_test.cpp
    retrieval/mu_distribution_test.cpp
    retrieval/ratio_distribution_test.cpp
    retrieval/laplace_spectrum_test.cpp
    retrieval/store_test.cpp
    retrieval/evaluation_test.cpp
    retrieval/indexer_test.cpp
    retrieval/search_test.cpp
  LIBS salient::retrieval salient::decompose salient::shapes salient::mesh TBB::tbb
    SQLite::SQLite3
)

# The retrieval web interface over real HTTP (in-process server, httplib
# client) and the `salient` program it compares against. Not
# salient_add_test: the cases share one indexed collection, built once by
# the WebFixture.Setup test (indexing dominates a case's time under the
# sanitizers), which every case requires.
add_executable(salient_web_tests
  web/web_fixture.cpp
  web/thumbnail_test.cpp
  web/server_test.cpp
  web/robustness_test.cpp
  cli/run_program.cpp
)
target_link_libraries(salient_web_tests PRIVATE salient::web
  salient::retrieval salient::shapes salient::mesh PkgConfig::HTTPLIB PNG::PNG
  nlohmann_json::nlohmann_json TBB::tbb salient_test_main GTest::gtest)
target_compile_definitions(salient_web_tests PRIVATE
  SALIENT_CLI_PATH="$<TARGET_FILE:salient>")
add_dependencies(salient_web_tests salient)
salient_set_warnings(salient_web_tests)
set(salient_web_fixture ${CMAKE_BINARY_DIR}/test-tmp/web-fixture)
add_test(NAME WebFixture.Setup
  COMMAND salient_web_tests --gtest_filter=WebFixtureSetup.DISABLED_Build
    --gtest_also_run_disabled_tests)
set_tests_properties(WebFixture.Setup PROPERTIES
  FIXTURES_SETUP salient_web_collection
  ENVIRONMENT "SALIENT_WEB_FIXTURE=${salient_web_fixture}")
# (the set-up case itself is left out of the discovered list: it runs
# only as WebFixture.Setup)
gtest_discover_tests(salient_web_tests DISCOVERY_TIMEOUT 60
  TEST_FILTER "-WebFixtureSetup.*"
  PROPERTIES ENVIRONMENT "SALIENT_WEB_FIXTURE=${salient_web_fixture}"
    FIXTURES_REQUIRED salient_web_collection)

# The web interface in headless Chromium (Debian package `chromium`), driven
# by tests/web/browser_test.py against `salient serve`.
option(SALIENT_BROWSER_TESTS "Test the web interface in headless Chromium" ON)
if(SALIENT_BROWSER_TESTS)
  find_program(SALIENT_CHROMIUM NAMES chromium chromium-browser)
  if(NOT SALIENT_CHROMIUM)
    message(FATAL_ERROR
      "The browser test needs Chromium, which was not found: install it "
      "(scripts/install-deps.sh, or apt-get install chromium), or configure "
      "with -DSALIENT_BROWSER_TESTS=OFF to leave the browser test out.")
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME WebBrowser.ThumbnailAndModelViews
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/web/browser_test.py
      --salient $<TARGET_FILE:salient> --chromium ${SALIENT_CHROMIUM})
  # about 4 s in Release; indexing with the instrumented program takes
  # half a minute, so the sanitizer pass leaves it out
  set(salient_browser_labels browser)
  if(SALIENT_SANITIZE)
    list(APPEND salient_browser_labels slow)
  endif()
  set_tests_properties(WebBrowser.ThumbnailAndModelViews PROPERTIES
    LABELS "${salient_browser_labels}" TIMEOUT 300
    ENVIRONMENT "SALIENT_TEST_TMP=${CMAKE_BINARY_DIR}/test-tmp")
endif()

add_subdirectory(fuzz)
add_subdirectory(cli)
