cmake_minimum_required(VERSION 3.18)
project(gid_pin_native LANGUAGES CXX)
# Built by scikit-build-core from the repository's pyproject.toml (cmake.source-dir = "src/native").
#
# Pinocchio, Eigen and Boost come from Python packages: the `pin` wheel (libpinocchio with its C++
# headers, Boost from cmeel-boost) and cmeel-eigen, each under a site-packages/cmeel.prefix.  The
# extension links libpinocchio_default and libboost_serialization from there, and finds them at run time
# next to itself in site-packages.  A rebuild with nothing changed reuses the core (see GID_PIN_NATIVE_CACHE).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
# Pinocchio: the copy `import pinocchio` finds, i.e. the one the installed package will import (the target
# venv's own once `pin` is installed there, else the build environment's).  Eigen's headers: the first
# cmeel.prefix on sys.path that has them (PyPI cmeel-eigen, a build requirement, so the build environment's
# at least): the `pin` wheel does not ship them, so the two prefixes can differ.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c [=[
import pathlib, sys
import pinocchio
pin = next(x for x in pathlib.Path(pinocchio.__file__).resolve().parents if x.name == "cmeel.prefix")
cands = [pin]
for entry in sys.path:
    e = pathlib.Path(entry or ".").resolve()
    cands += [e / "cmeel.prefix", *(x for x in e.parents if x.name == "cmeel.prefix")]
eigen = next((c for c in cands if (c / "include" / "eigen3" / "Eigen" / "Core").is_file()), None)
sys.stdout.write(f"{pin};{eigen or ''}")
]=]
  OUTPUT_VARIABLE _prefixes RESULT_VARIABLE _found)
list(LENGTH _prefixes _n)
if(NOT _found EQUAL 0 OR NOT _n EQUAL 2)
  message(FATAL_ERROR "gid_pin: Pinocchio's C++ headers not found (`import pinocchio` failed, the `pin` wheel)")
endif()
list(GET _prefixes 0 CMEEL_PREFIX)
list(GET _prefixes 1 EIGEN_PREFIX)
if(NOT EXISTS "${CMEEL_PREFIX}/include/pinocchio/multibody.hpp")
  message(FATAL_ERROR "gid_pin: Pinocchio's C++ headers not found in ${CMEEL_PREFIX}/include (the `pin` wheel)")
endif()
if(EIGEN_PREFIX STREQUAL "")
  message(FATAL_ERROR "gid_pin: Eigen's headers not found in any cmeel.prefix on the build's sys.path "
                      "(PyPI cmeel-eigen, a build requirement: pip installs it unless --no-build-isolation)")
endif()
set(EIGEN_INCLUDE "${EIGEN_PREFIX}/include/eigen3")
message(STATUS "gid_pin: Pinocchio and Boost from ${CMEEL_PREFIX}, Eigen from ${EIGEN_INCLUDE}")

execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)

# A compiled core whose inputs are all unchanged is reused, not compiled again.  pip's isolated builds
# put Pinocchio, Eigen and nanobind under a new temporary directory each time, so every command line and
# every header path changes and the build directory alone cannot tell that nothing did: the key is the
# content instead (this folder's sources, the headers that carry Pinocchio's, Eigen's, Boost's and
# nanobind's versions, the compiler, the flags, the Python ABI).  -DGID_PIN_NATIVE_CACHE=OFF compiles always.
option(GID_PIN_NATIVE_CACHE "reuse a compiled core built from the same inputs" ON)
set(GID_PIN_NATIVE_CACHE_DIR "${CMAKE_BINARY_DIR}/../native-cache" CACHE PATH "where compiled cores are kept")
file(GLOB _sources RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp" "${CMAKE_CURRENT_SOURCE_DIR}/*.hpp")
list(SORT _sources)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _config)
set(_key "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} "
         "${CMAKE_CXX_FLAGS_${_config}} ${CMAKE_SHARED_LINKER_FLAGS} ${Python_SOABI} ${Python_VERSION}")
foreach(_f IN LISTS _sources ITEMS CMakeLists.txt)
  file(SHA256 "${CMAKE_CURRENT_SOURCE_DIR}/${_f}" _h)
  string(APPEND _key " ${_f}=${_h}")
endforeach()
foreach(_f "${CMEEL_PREFIX}/include/pinocchio/config.hpp" "${CMEEL_PREFIX}/include/boost/version.hpp"
           "${EIGEN_INCLUDE}/Eigen/src/Core/util/Macros.h" "${nanobind_ROOT}/../include/nanobind/nanobind.h")
  if(EXISTS "${_f}")
    file(SHA256 "${_f}" _h)
    string(APPEND _key " ${_h}")
  endif()
endforeach()
string(SHA256 _key "${_key}")
set(_cached "${GID_PIN_NATIVE_CACHE_DIR}/${_key}/_native${CMAKE_SHARED_MODULE_SUFFIX}")
if(Python_SOABI)
  set(_cached "${GID_PIN_NATIVE_CACHE_DIR}/${_key}/_native.${Python_SOABI}${CMAKE_SHARED_MODULE_SUFFIX}")
endif()

if(GID_PIN_NATIVE_CACHE AND EXISTS "${_cached}")
  message(STATUS "gid_pin: the compiled core is unchanged, reused from ${_cached} (nothing to compile)")
  install(FILES "${_cached}" DESTINATION gid_pin PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
          GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
else()
  find_package(nanobind CONFIG REQUIRED)
  find_library(PINOCCHIO_DEFAULT pinocchio_default PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
  find_library(BOOST_SERIALIZATION boost_serialization PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)

  nanobind_add_module(_native NB_STATIC NOMINSIZE bind_observer.cpp bind_task.cpp coulomb.cpp law.cpp loops.cpp module.cpp
                      observer.cpp pinocchio_calls.cpp task_law.cpp)
  target_include_directories(_native SYSTEM PRIVATE "${CMEEL_PREFIX}/include" "${EIGEN_INCLUDE}")
  # the compile definitions of pinocchio::pinocchio_default (its CMake config in the wheel)
  target_compile_definitions(_native PRIVATE
    BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    BOOST_FUSION_INVOKE_MAX_ARITY=12 PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION)
  target_link_libraries(_native PRIVATE "${PINOCCHIO_DEFAULT}" "${BOOST_SERIALIZATION}")
  # at run time: site-packages/gid_pin/_native.so -> site-packages/cmeel.prefix/lib (an installed wheel, an
  # editable install), or the prefix it was built against
  set_target_properties(_native PROPERTIES
    BUILD_WITH_INSTALL_RPATH ON
    INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;${CMEEL_PREFIX}/lib")
  install(TARGETS _native LIBRARY DESTINATION gid_pin)
  if(GID_PIN_NATIVE_CACHE)  # kept for the next build with the same inputs (written whole, then renamed)
    get_filename_component(_dir "${_cached}" DIRECTORY)
    add_custom_command(TARGET _native POST_BUILD
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${_dir}"
      COMMAND "${CMAKE_COMMAND}" -E copy "$<TARGET_FILE:_native>" "${_cached}.part"
      COMMAND "${CMAKE_COMMAND}" -E rename "${_cached}.part" "${_cached}"
      VERBATIM)
  endif()
endif()

# The shipped files, from the repository itself (no second copy): the paper's RP arm and the configs,
# under gid_pin/data in the wheel (gid_pin.shipped.examples_dir finds them there, or in a checkout)
set(GID_REPO "${CMAKE_CURRENT_SOURCE_DIR}/../..")
install(FILES "${GID_REPO}/urdf/rp.urdf" DESTINATION gid_pin/data/urdf)
install(DIRECTORY "${GID_REPO}/configs/" DESTINATION gid_pin/data/configs FILES_MATCHING PATTERN "*.yaml")
