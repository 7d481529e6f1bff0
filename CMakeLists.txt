cmake_minimum_required(VERSION 3.25)
project(rtsim VERSION 0.1.0 LANGUAGES CXX)

# C++17: the ABI of Debian's SystemC 2.3.4 package.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(RTSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(RTSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzzing (preset `fuzz`, clang, scripts/fuzz.sh): every library instrumented for libFuzzer's
# coverage and built with ASan + UBSan; the program rtsim_fuzz links libFuzzer (fuzz/).
option(RTSIM_FUZZ "Instrument for libFuzzer (clang) with ASan + UBSan and build rtsim_fuzz" OFF)
if(RTSIM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# ---- dependencies (Debian 12 packages; see scripts/install-deps.sh) ----
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(OpenImageIO REQUIRED)
# OpenImageIO's exported targets name /usr/include/opencv4, which need not exist.
foreach(tgt OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${tgt})
    get_target_property(_inc ${tgt} INTERFACE_INCLUDE_DIRECTORIES)
    if(_inc)
      list(FILTER _inc EXCLUDE REGEX "opencv4")
      set_target_properties(${tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_inc}")
    endif()
  endif()
endforeach()
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)
find_package(Threads REQUIRED)

# The libraries and the arrows between them come from layers.json (one library per folder;
# scripts/check_layers.py holds every #include to the same arrows). Here: what each library
# links from outside the project.
set(rtsim_datapath_EXTERNAL glm::glm)
set(rtsim_scene_EXTERNAL tinygltf OpenImageIO::OpenImageIO TBB::tbb)
set(rtsim_golden_EXTERNAL TBB::tbb Threads::Threads)
set(rtsim_rtl_EXTERNAL PkgConfig::SYSTEMC nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
set(rtsim_util_EXTERNAL OpenImageIO::OpenImageIO glm::glm)
set(rtsim_config_EXTERNAL nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
set(rtsim_fidelity_EXTERNAL nlohmann_json::nlohmann_json)
set(rtsim_run_EXTERNAL nlohmann_json::nlohmann_json)
set(rtsim_report_EXTERNAL nlohmann_json::nlohmann_json)
set(rtsim_study_EXTERNAL nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
set(rtsim_cli_EXTERNAL CLI11::CLI11 nlohmann_json::nlohmann_json)

# rtsim_library(NAME FOLDER USES...): a static library of the folder's *.cpp files (its
# sub-folders' too) except tests and a program's *_main.cpp; header-only folders become
# INTERFACE libraries.
function(rtsim_library name folder)
  file(GLOB_RECURSE _src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${folder}/*.cpp)
  list(FILTER _src EXCLUDE REGEX "(_test|_main)\\.cpp$")
  if(_src)
    add_library(${name} STATIC ${_src})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN} ${${name}_EXTERNAL})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN} ${${name}_EXTERNAL})
  endif()
endfunction()

file(READ ${CMAKE_SOURCE_DIR}/layers.json _layers)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/layers.json)
string(JSON _count LENGTH "${_layers}" libraries)
math(EXPR _last "${_count} - 1")
foreach(i RANGE ${_last})
  string(JSON _name GET "${_layers}" libraries ${i} name)
  string(JSON _folder GET "${_layers}" libraries ${i} folder)
  string(JSON _nuses LENGTH "${_layers}" libraries ${i} uses)
  set(_uses "")
  if(_nuses GREATER 0)
    math(EXPR _ulast "${_nuses} - 1")
    foreach(u RANGE ${_ulast})
      string(JSON _use GET "${_layers}" libraries ${i} uses ${u})
      list(APPEND _uses ${_use})
    endforeach()
  endif()
  rtsim_library(${_name} ${_folder} ${_uses})
  list(APPEND RTSIM_LIBRARIES ${_name})
endforeach()

target_compile_definitions(rtsim_report PRIVATE RTSIM_CONFIG_DIR="${CMAKE_SOURCE_DIR}/configs")
target_compile_definitions(rtsim_config PRIVATE RTSIM_CONFIG_DIR="${CMAKE_SOURCE_DIR}/configs")

add_executable(rtsim sim/cli/rtsim_main.cpp)
target_link_libraries(rtsim PRIVATE rtsim_cli)

# The include check: every build fails on an #include that points up the layers.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB_RECURSE _all_sources CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/*.h ${CMAKE_SOURCE_DIR}/*.cpp)
list(FILTER _all_sources EXCLUDE REGEX "^${CMAKE_SOURCE_DIR}/(build|out)/")
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/check_layers.stamp
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_layers.py
          --root ${CMAKE_SOURCE_DIR} --stamp ${CMAKE_BINARY_DIR}/check_layers.stamp
  DEPENDS ${_all_sources} ${CMAKE_SOURCE_DIR}/layers.json ${CMAKE_SOURCE_DIR}/scripts/check_layers.py
  COMMENT "Checking that every #include points down the layers (layers.json)")
add_custom_target(check_layers ALL DEPENDS ${CMAKE_BINARY_DIR}/check_layers.stamp)

enable_testing()
add_subdirectory(fuzz)
add_subdirectory(tests)
add_subdirectory(bench)
