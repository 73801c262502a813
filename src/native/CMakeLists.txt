cmake_minimum_required(VERSION 3.18)
project(gid_pin_native LANGUAGES CXX)
# Built by scikit-build-core from the repository's pyproject.toml (cmake.source-dir = "src/native").
#
# Pinocchio, Eigen and Boost come from the Python packages pip installs as build requirements:
# the `pin` wheel (libpinocchio with its C++ headers, Boost from cmeel-boost) and cmeel-eigen, all
# under site-packages/cmeel.prefix.  The extension links libpinocchio_default and
# libboost_serialization from there, and finds them at run time next to itself in site-packages.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
    "import pathlib, pinocchio, sys; p = pathlib.Path(pinocchio.__file__).resolve(); sys.stdout.write(str(next(x for x in p.parents if x.name == 'cmeel.prefix')))"
  OUTPUT_VARIABLE CMEEL_PREFIX RESULT_VARIABLE _found)
if(NOT _found EQUAL 0 OR NOT EXISTS "${CMEEL_PREFIX}/include/pinocchio/multibody.hpp")
  message(FATAL_ERROR "gid_pin: Pinocchio's C++ headers not found (the `pin` wheel's cmeel.prefix): ${CMEEL_PREFIX}")
endif()
if(NOT EXISTS "${CMEEL_PREFIX}/include/eigen3/Eigen/Core")
  message(FATAL_ERROR "gid_pin: Eigen's headers not found in ${CMEEL_PREFIX}/include/eigen3 (PyPI cmeel-eigen)")
endif()
message(STATUS "gid_pin: Pinocchio, Eigen and Boost from ${CMEEL_PREFIX}")

execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

find_library(PINOCCHIO_DEFAULT pinocchio_default PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
find_library(BOOST_SERIALIZATION boost_serialization PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)

nanobind_add_module(_native NB_STATIC NOMINSIZE law.cpp loops.cpp module.cpp)
target_include_directories(_native SYSTEM PRIVATE "${CMEEL_PREFIX}/include" "${CMEEL_PREFIX}/include/eigen3")
# the compile definitions of pinocchio::pinocchio_default (its CMake config in the wheel)
target_compile_definitions(_native PRIVATE
  BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
  BOOST_FUSION_INVOKE_MAX_ARITY=12 PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION)
target_link_libraries(_native PRIVATE "${PINOCCHIO_DEFAULT}" "${BOOST_SERIALIZATION}")
# at run time: site-packages/gid_pin/_native.so -> site-packages/cmeel.prefix/lib (an installed wheel), or the
# prefix it was built against (an editable install)
set_target_properties(_native PROPERTIES
  BUILD_WITH_INSTALL_RPATH ON
  INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;${CMEEL_PREFIX}/lib")
install(TARGETS _native LIBRARY DESTINATION gid_pin)

# The shipped files, from the repository itself (no second copy): the paper's RP arm and the configs,
# under gid_pin/data in the wheel (gid_pin.shipped.examples_dir finds them there, or in a checkout)
set(GID_REPO "${CMAKE_CURRENT_SOURCE_DIR}/../..")
install(FILES "${GID_REPO}/urdf/rp.urdf" DESTINATION gid_pin/data/urdf)
install(DIRECTORY "${GID_REPO}/configs/" DESTINATION gid_pin/data/configs FILES_MATCHING PATTERN "*.yaml")
