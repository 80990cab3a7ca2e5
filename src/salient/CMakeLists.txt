# SPDX-License-Identifier: GPL-3.0-or-later
salient_add_module(NAME core
  SOURCES
    core/error.cpp
    core/assert.cpp
    core/atomic_file.cpp
)

salient_add_module(NAME mesh
  SOURCES
    mesh/triangle_mesh.cpp
    mesh/io.cpp
    mesh/io_off.cpp
    mesh/io_obj.cpp
    mesh/io_ply.cpp
    mesh/io_stl.cpp
    mesh/io_seg.cpp
    mesh/topology.cpp
    mesh/dual_graph.cpp
    mesh/geodesics.cpp
    mesh/statistics.cpp
  DEPS core
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb
)

salient_add_module(NAME shapes
  SOURCES
    shapes/shapes.cpp
    shapes/detail/implicit_surface.cpp
  DEPS mesh
  PRIVATE_DEPS TBB::tbb
)

salient_add_module(NAME salience
  SOURCES
    salience/protrusion.cpp
    salience/representatives.cpp
    salience/boundary_strength.cpp
  DEPS mesh
  PRIVATE_DEPS TBB::tbb
)

salient_add_module(NAME decompose
  SOURCES
    decompose/locales.cpp
    decompose/haar_search.cpp
    decompose/min_cut.cpp
    decompose/segmentation_metrics.cpp
    decompose/sdf_baseline.cpp
    decompose/part_salience.cpp
    decompose/katz_tal.cpp
    decompose/decomposition.cpp
  DEPS salience mesh
  PRIVATE_DEPS TBB::tbb Boost::graph CGAL::CGAL
)

salient_add_module(NAME watermark
  SOURCES
    watermark/detail/keystream.cpp
    watermark/detail/record_reader.cpp
    watermark/pattern.cpp
    watermark/key.cpp
    watermark/location_index.cpp
    watermark/local_parameterization.cpp
    watermark/embed.cpp
    watermark/verify.cpp
    watermark/attacks.cpp
    watermark/mesh_id.cpp
    watermark/lut_recovery.cpp
    watermark/yeo_yeung.cpp
    watermark/metrics.cpp
  DEPS mesh
  PRIVATE_DEPS TBB::tbb PkgConfig::SODIUM CGAL::CGAL PNG::PNG
)
# Validity must not depend on the build: no fused multiply-add contraction
# (watermark/location_index.cpp).
target_compile_options(salient_watermark PRIVATE -ffp-contract=off)

salient_add_module(NAME retrieval
  SOURCES
    retrieval/sphere_map.cpp
    retrieval/sphere_stretch.cpp
    retrieval/sphere_surgery.cpp
    retrieval/sphere_proxy.cpp
    retrieval/icosphere.cpp
    retrieval/descriptors.cpp
    retrieval/similarity.cpp
    retrieval/overlap_bound.cpp
    retrieval/d2.cpp
    retrieval/mu_distribution.cpp
    retrieval/ratio_distribution.cpp
    retrieval/laplace_spectrum.cpp
    retrieval/store.cpp
    retrieval/evaluation.cpp
    retrieval/indexer.cpp
    retrieval/search.cpp
    retrieval/synthetic.cpp
  DEPS decompose salience mesh
  PRIVATE_DEPS TBB::tbb CGAL::CGAL SQLite::SQLite3 PkgConfig::SODIUM
    Spectra::Spectra Boost::headers
)

# The retrieval user interface over HTTP (cpp-httplib, Debian's
# libcpp-httplib-dev: a compiled library with a pkg-config file). The files
# under web/ are embedded into the library at build time.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
set(SALIENT_WEB_ASSETS index.html app.js style.css)
list(TRANSFORM SALIENT_WEB_ASSETS PREPEND ${PROJECT_SOURCE_DIR}/web/
  OUTPUT_VARIABLE salient_web_asset_files)
string(REPLACE ";" "," salient_web_asset_list "${SALIENT_WEB_ASSETS}")
set(salient_web_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/web/assets_data.cpp)
add_custom_command(
  OUTPUT ${salient_web_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${salient_web_assets_cpp}
    -DROOT=${PROJECT_SOURCE_DIR}/web -DFILES=${salient_web_asset_list}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/web/embed_assets.cmake
  DEPENDS ${salient_web_asset_files}
    ${CMAKE_CURRENT_SOURCE_DIR}/web/embed_assets.cmake
  COMMENT "Embedding web/ into salient::web"
  VERBATIM)

salient_add_module(NAME web
  SOURCES
    web/query_json.cpp
    web/thumbnail.cpp
    web/assets.cpp
    web/server.cpp
    ${salient_web_assets_cpp}
  DEPS retrieval decompose salience mesh
  PUBLIC_LIBS nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::HTTPLIB PNG::PNG Threads::Threads
)
