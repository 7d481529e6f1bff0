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

# rtsim_unit(NAME DIR DEPS...): one static library per folder, made of the folder's
# *.cpp files except tests; header-only folders become INTERFACE libraries.
function(rtsim_unit name dir)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  list(FILTER _src EXCLUDE REGEX "_test\\.cpp$")
  if(_src)
    add_library(${name} STATIC ${_src})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

# Include rules of DESIGN.md: every dependency points down this list.
rtsim_unit(rtsim_datapath datapath glm::glm)
rtsim_unit(rtsim_scene scene rtsim_datapath tinygltf OpenImageIO::OpenImageIO TBB::tbb)
rtsim_unit(rtsim_golden golden rtsim_datapath rtsim_scene TBB::tbb Threads::Threads)
rtsim_unit(rtsim_rtl rtl_model rtsim_datapath PkgConfig::SYSTEMC nlohmann_json::nlohmann_json
           tomlplusplus::tomlplusplus)
rtsim_unit(rtsim_memory memory rtsim_rtl)
rtsim_unit(rtsim_intersection_unit intersection_unit rtsim_rtl)
rtsim_unit(rtsim_traversal_unit traversal_unit rtsim_rtl)
rtsim_unit(rtsim_shading_unit shading_unit rtsim_rtl)
rtsim_unit(rtsim_traces traces rtsim_rtl)
rtsim_unit(rtsim_sim sim rtsim_datapath rtsim_scene rtsim_golden rtsim_rtl rtsim_memory
           rtsim_traces rtsim_intersection_unit rtsim_traversal_unit rtsim_shading_unit
           OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json CLI11::CLI11
           tomlplusplus::tomlplusplus)

target_compile_definitions(rtsim_sim PRIVATE RTSIM_CONFIG_DIR="${CMAKE_SOURCE_DIR}/configs")

add_executable(rtsim sim/main/rtsim_main.cpp)
target_link_libraries(rtsim PRIVATE rtsim_sim)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
