cmake_minimum_required(VERSION 3.18)
project(prrr_pin_core LANGUAGES NONE)
include(CheckLanguage)
check_language(CXX)
if(NOT CMAKE_CXX_COMPILER)
  # one line, short enough that CMake does not wrap it
  message(FATAL_ERROR "prrr_pin's core needs a C++17 compiler: apt-get install g++, or set CXX")
endif()
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)
# pinocchio and proxsuite live in the wheels' cmeel prefix
execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE CMEEL_PREFIX)
list(APPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")
find_package(pinocchio CONFIG REQUIRED)
find_package(proxsuite CONFIG REQUIRED COMPONENTS proxsuite)
find_package(coal CONFIG REQUIRED)
# a built-in part is one file of its kind's folder, found here; model.cpp holds Pinocchio's
# serialization, the one heavy translation unit: an edit elsewhere recompiles only its own file
file(GLOB PARTS CONFIGURE_DEPENDS src/tasks/*.cpp src/objective/*.cpp src/limits/*.cpp
     src/methods/*.cpp)
nanobind_add_module(_core NOMINSIZE
  src/model.cpp src/dynamics.cpp src/figures.cpp src/state.cpp src/kinds.cpp src/proxqp.cpp
  src/loop.cpp src/trajectories.cpp src/python_parts.cpp src/bind_state.cpp src/bind_kinds.cpp
  src/bindings.cpp ${PARTS})
target_link_libraries(_core PRIVATE pinocchio::pinocchio proxsuite::proxsuite coal::coal)
# the headers every file reads (Eigen, Pinocchio's model, nanobind), parsed once: a part's file
# then compiles in a few seconds
target_precompile_headers(_core PRIVATE src/bindings.hpp)
# its serialization headers come first, in their own order (model.cpp)
set_source_files_properties(src/model.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
# beside the package, finding the wheels' libraries in site-packages/cmeel.prefix/lib
set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _core LIBRARY DESTINATION prrr_pin)
# its type stubs, generated from the built module by nanobind's stub generator (the bound
# classes' signatures and docstrings): prrr_pin/py.typed holds for the core too
nanobind_add_stub(_core_stub MODULE _core OUTPUT _core.pyi PYTHON_PATH $<TARGET_FILE_DIR:_core>
                  DEPENDS _core)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_core.pyi" DESTINATION prrr_pin)
# the releases it links: the wheels' shared libraries carry no version in their names, so
# prrr_pin loads the core only beside these (prrr_pin/native.py)
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/_core_build.txt"
     "pin ${pinocchio_VERSION}\nproxsuite ${proxsuite_VERSION}\ncoal ${coal_VERSION}\n")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_core_build.txt" DESTINATION prrr_pin)
