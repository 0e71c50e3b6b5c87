# A studio plug-in's view of an installed feathers: find_package, link the
# core and the stub Ri layer, load the installed feather_detail.so.
cmake_minimum_required(VERSION 3.20)
project(feathers_consumer LANGUAGES CXX)
find_package(feathers 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE feathers::core feathers::ri)
target_compile_definitions(consumer PRIVATE
  FEATHER_DETAIL_PATH="${FEATHERS_PROCEDURAL_DIR}/feather_detail.so")
