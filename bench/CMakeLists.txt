# SPDX-License-Identifier: GPL-3.0-or-later
# Google Benchmark suites (<module>_bench) and programs that print the tables
# kept in docs/performance.md.
add_executable(mesh_bench mesh_bench.cpp)
target_link_libraries(mesh_bench PRIVATE salient::mesh salient::shapes
  benchmark::benchmark)
target_include_directories(mesh_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(mesh_bench)

add_executable(foundation_table foundation_table.cpp)
target_link_libraries(foundation_table PRIVATE salient::mesh salient::shapes)
target_include_directories(foundation_table PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(foundation_table)

add_executable(decompose_bench decompose_bench.cpp)
target_link_libraries(decompose_bench PRIVATE salient::decompose
  salient::salience salient::mesh salient::shapes benchmark::benchmark)
target_include_directories(decompose_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(decompose_bench)

add_executable(salience_bench salience_bench.cpp)
target_link_libraries(salience_bench PRIVATE salient::salience salient::mesh
  salient::shapes benchmark::benchmark)
target_include_directories(salience_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(salience_bench)

add_executable(segmentation_bench segmentation_bench.cpp)
target_link_libraries(segmentation_bench PRIVATE salient::decompose
  salient::salience salient::mesh CLI11::CLI11 TBB::tbb)
target_include_directories(segmentation_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(segmentation_bench)

add_executable(decompose_scaling decompose_scaling.cpp)
target_link_libraries(decompose_scaling PRIVATE salient::decompose
  salient::shapes salient::mesh CLI11::CLI11)
target_include_directories(decompose_scaling PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(decompose_scaling)

add_executable(katz_tal_bench katz_tal_bench.cpp)
target_link_libraries(katz_tal_bench PRIVATE salient::decompose salient::mesh)
target_include_directories(katz_tal_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(katz_tal_bench)

add_executable(part_salience_bench part_salience_bench.cpp)
target_link_libraries(part_salience_bench PRIVATE salient::decompose
  salient::mesh salient::shapes)
target_include_directories(part_salience_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(part_salience_bench)

add_executable(watermark_bench watermark_bench.cpp)
target_link_libraries(watermark_bench PRIVATE salient::watermark salient::mesh
  salient::shapes)
target_include_directories(watermark_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(watermark_bench)

add_executable(decompose_robustness decompose_robustness.cpp)
target_link_libraries(decompose_robustness PRIVATE salient::decompose
  salient::shapes salient::mesh CLI11::CLI11)
target_include_directories(decompose_robustness PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(decompose_robustness)

add_executable(watermark_experiments watermark_experiments.cpp)
target_link_libraries(watermark_experiments PRIVATE salient::watermark salient::mesh salient::shapes CGAL::CGAL TBB::tbb CLI11::CLI11)
target_include_directories(watermark_experiments PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(watermark_experiments)

add_executable(watermark_baseline_bench watermark_baseline_bench.cpp)
target_link_libraries(watermark_baseline_bench PRIVATE salient::watermark salient::mesh salient::shapes CLI11::CLI11)
target_include_directories(watermark_baseline_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(watermark_baseline_bench)

add_executable(sphere_map_bench sphere_map_bench.cpp)
target_link_libraries(sphere_map_bench PRIVATE salient::retrieval salient::decompose salient::mesh salient::shapes CLI11::CLI11)
target_include_directories(sphere_map_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(sphere_map_bench)

add_executable(descriptor_bench descriptor_bench.cpp)
target_link_libraries(descriptor_bench PRIVATE salient::retrieval salient::salience salient::mesh salient::shapes benchmark::benchmark)
target_include_directories(descriptor_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(descriptor_bench)

add_executable(retrieval_bench retrieval_bench.cpp)
target_link_libraries(retrieval_bench PRIVATE salient::retrieval salient::mesh
  CLI11::CLI11 TBB::tbb)
target_include_directories(retrieval_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(retrieval_bench)

add_executable(retrieval_scale_bench retrieval_scale_bench.cpp)
target_link_libraries(retrieval_scale_bench PRIVATE salient::retrieval
  CLI11::CLI11)
target_include_directories(retrieval_scale_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(retrieval_scale_bench)

add_executable(web_bench web_bench.cpp)
target_link_libraries(web_bench PRIVATE salient::web salient::shapes
  salient::mesh PkgConfig::HTTPLIB nlohmann_json::nlohmann_json CLI11::CLI11)
target_include_directories(web_bench PRIVATE ${PROJECT_SOURCE_DIR})
salient_set_warnings(web_bench)
