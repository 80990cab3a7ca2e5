# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(salient
  main.cpp
  info.cpp
  generate.cpp
  demo.cpp
  convert.cpp
  eval.cpp
  decompose.cpp
  watermark.cpp
  attack.cpp
  retrieval.cpp
  serve.cpp
)
target_include_directories(salient PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(salient PRIVATE
  salient::web salient::retrieval salient::decompose salient::watermark salient::salience salient::mesh salient::shapes CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
salient_set_warnings(salient)
