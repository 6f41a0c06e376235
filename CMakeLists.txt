cmake_minimum_required(VERSION 3.25)
project(roadbrdf VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Portable optimisation: x86-64-v2 runs on every x86-64 machine of the last decade. No -ffast-math:
# the model relies on IEEE behaviour of exp/erfc underflow at grazing angles.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=x86-64-v2)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

option(ROADBRDF_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
if(ROADBRDF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Under AddressSanitizer Eigen switches to its own aligned malloc; Debian's Ceres was built without it and frees
  # Eigen's matrices with free(): both sides must allocate alike (glibc's malloc is 16-byte aligned, as Eigen needs
  # with x86-64-v2).
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  # GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s regex compiler (the std::function of its NFA states,
  # _NFA::_M_insert_*) when it is instrumented; the member is initialised on every path. layout_check.cpp is the one
  # file that compiles a std::regex.
  set_property(SOURCE src/io_in/layout_check.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()

# Fuzz targets (tests/fuzz/fuzz_*.cpp, docs/fuzzing.md): a separate configuration with clang, whose libFuzzer
# and sanitizers instrument every library; scripts/fuzz.sh configures, builds and runs them.
option(ROADBRDF_FUZZ "Build the libFuzzer targets (clang only; a separate build directory)" OFF)
if(ROADBRDF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROADBRDF_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)  # as for ROADBRDF_SANITIZE above
endif()

find_package(OpenMP REQUIRED)
# The MPI build (`make mpi`, build-mpi/, docs/scaling.md): Debian's OpenMPI and the OpenMPI flavour of HDF5. Only
# parallel/ranks_mpi.cpp sees MPI; every other file is the same in both builds.
option(ROADBRDF_MPI "Build against MPI and parallel HDF5 (a separate build directory)" OFF)
if(ROADBRDF_MPI)
  find_package(MPI REQUIRED COMPONENTS C CXX)
  set(HDF5_PREFER_PARALLEL TRUE)
  if(NOT HDF5_C_COMPILER_EXECUTABLE AND EXISTS /usr/bin/h5pcc.openmpi)
    set(HDF5_C_COMPILER_EXECUTABLE /usr/bin/h5pcc.openmpi)
  endif()
  set(ROADBRDF_STATIC_HDF5 OFF CACHE BOOL "" FORCE)
endif()
# HL: the dimension-scale API (H5DS) lives in libhdf5_hl.
find_package(HDF5 REQUIRED COMPONENTS C HL)
if(ROADBRDF_MPI AND NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "ROADBRDF_MPI: the HDF5 found (${HDF5_C_LIBRARIES}) is not the parallel one (libhdf5-openmpi-dev)")
endif()
add_library(hdf5_c INTERFACE)
target_include_directories(hdf5_c INTERFACE ${HDF5_INCLUDE_DIRS})
# Static HDF5 (default): Debian's shared libhdf5 pulls in libcurl, OpenSSL, GnuTLS, Kerberos and LDAP for its
# S3 (ROS3) driver, ~40 shared libraries whose loading costs ~30 ms at every start of the tool. The static
# archive only links the object files we use, and the ROS3 driver is not among them.
option(ROADBRDF_STATIC_HDF5 "Link HDF5 statically (faster start-up)" ON)
set(_hdf5_link ${HDF5_C_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
if(ROADBRDF_STATIC_HDF5)
  list(GET HDF5_C_LIBRARIES 0 _hdf5_so)
  list(GET HDF5_C_HL_LIBRARIES 0 _hdf5_hl_so)
  string(REGEX REPLACE "\\.so$" ".a" _hdf5_a "${_hdf5_so}")
  string(REGEX REPLACE "\\.so$" ".a" _hdf5_hl_a "${_hdf5_hl_so}")
  if(EXISTS "${_hdf5_a}" AND EXISTS "${_hdf5_hl_a}")
    find_library(SZ_LIBRARY sz)
    find_package(ZLIB REQUIRED)
    # Imported targets, so that the link line puts what the archives need (zlib, ...) after them.
    add_library(hdf5_static STATIC IMPORTED)
    set(_hdf5_static_needs ZLIB::ZLIB ${CMAKE_DL_LIBS} m)
    if(SZ_LIBRARY)
      list(APPEND _hdf5_static_needs ${SZ_LIBRARY})
    endif()
    set_target_properties(hdf5_static PROPERTIES IMPORTED_LOCATION "${_hdf5_a}"
                          INTERFACE_LINK_LIBRARIES "${_hdf5_static_needs}")
    add_library(hdf5_hl_static STATIC IMPORTED)
    set_target_properties(hdf5_hl_static PROPERTIES IMPORTED_LOCATION "${_hdf5_hl_a}" INTERFACE_LINK_LIBRARIES hdf5_static)
    set(_hdf5_link hdf5_hl_static hdf5_static)
    message(STATUS "HDF5: static ${_hdf5_a}")
  else()
    message(STATUS "HDF5: no static archive next to ${_hdf5_so}; linking the shared library")
  endif()
endif()
target_link_libraries(hdf5_c INTERFACE ${_hdf5_link})
if(ROADBRDF_MPI)
  target_link_libraries(hdf5_c INTERFACE MPI::MPI_C)  # parallel HDF5's headers include mpi.h
endif()
target_compile_definitions(hdf5_c INTERFACE ${HDF5_C_DEFINITIONS})
add_library(rb_generated INTERFACE)
target_include_directories(rb_generated INTERFACE ${CMAKE_BINARY_DIR}/generated)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(doctest REQUIRED)
find_package(Ceres QUIET)
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(FFTW3 IMPORTED_TARGET fftw3)
endif()

# Version and commit go into every file's provenance. A commit or a checkout makes the next build configure
# again (CMake watches HEAD and the branch's ref), so that the commit a file records is the one that was built.
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE ROADBRDF_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ROADBRDF_GIT_COMMIT)
  set(ROADBRDF_GIT_COMMIT "unknown")
endif()
execute_process(COMMAND git rev-parse --absolute-git-dir WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE _rb_git_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(_rb_git_dir AND EXISTS ${_rb_git_dir}/HEAD)
  set(_rb_git_watch ${_rb_git_dir}/HEAD)
  execute_process(COMMAND git symbolic-ref -q HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE _rb_git_ref OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  foreach(_rb_f ${_rb_git_ref} packed-refs)
    if(EXISTS ${_rb_git_dir}/${_rb_f})
      list(APPEND _rb_git_watch ${_rb_git_dir}/${_rb_f})
    endif()
  endforeach()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_rb_git_watch})
endif()
configure_file(src/version.h.in ${CMAKE_BINARY_DIR}/generated/version.h @ONLY)
file(READ ${CMAKE_SOURCE_DIR}/schemas/scene.schema.json SCENE_SCHEMA_TEXT)
file(READ ${CMAKE_SOURCE_DIR}/schemas/atlas.schema.json ATLAS_SCHEMA_TEXT)
configure_file(src/scene/schema_text.h.in ${CMAKE_BINARY_DIR}/generated/schema_text.h @ONLY)
file(READ ${CMAKE_SOURCE_DIR}/schemas/output-layout.json OUTPUT_LAYOUT_TEXT)
configure_file(src/io_in/layout_text.h.in ${CMAKE_BINARY_DIR}/generated/layout_text.h @ONLY)
# The planner's table of the size of second order (tables/, regenerated by `make tables`), compiled in.
set(SECOND_ORDER_SIZE_TEXT "")
if(EXISTS ${CMAKE_SOURCE_DIR}/tables/second-order-size.csv)
  file(READ ${CMAKE_SOURCE_DIR}/tables/second-order-size.csv SECOND_ORDER_SIZE_TEXT)
endif()
configure_file(src/plan/second_order_size_text.h.in ${CMAKE_BINARY_DIR}/generated/second_order_size_text.h @ONLY)
file(READ ${CMAKE_SOURCE_DIR}/schemas/road.schema.json ROAD_SCHEMA_TEXT)
file(READ ${CMAKE_SOURCE_DIR}/schemas/road-luminance-layout.json LUMINANCE_LAYOUT_TEXT)
file(READ ${CMAKE_SOURCE_DIR}/schemas/measured-rtable-layout.json MEASURED_RTABLE_LAYOUT_TEXT)
configure_file(src/io_in/road_schema_text.h.in ${CMAKE_BINARY_DIR}/generated/road_schema_text.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schemas/scene.schema.json
             ${CMAKE_SOURCE_DIR}/schemas/atlas.schema.json
             ${CMAKE_SOURCE_DIR}/schemas/output-layout.json ${CMAKE_SOURCE_DIR}/schemas/road.schema.json
             ${CMAKE_SOURCE_DIR}/schemas/road-luminance-layout.json ${CMAKE_SOURCE_DIR}/schemas/measured-rtable-layout.json
             ${CMAKE_SOURCE_DIR}/tables/second-order-size.csv)
find_package(ZLIB REQUIRED)

# The layers (docs/architecture.md). Every folder of src/ is one library that links only the layers below it, and
# sees only their headers: a layer's include directory holds a link to its own folder alone, so that
# `#include "plan/job.h"` in grids/ fails to compile ("No such file or directory") instead of running back up.
#   foundations   parallel (thread counts), storage (HDF5 RAII, atomic files)
#   physics       model -> integrate, scatter -> grids
#   scene         the typed scene, its parser and validator, the model factory
#   plan          the effect planner and the jobs (computation only, no files)
#   road          road luminance by EN 13201-3 / CIE 140 (geometry, photometry, r-tables; no files)
#   io_in, io_out measured-table and photometry formats; result files, checkpoints, the 4D writer
#   fit           fits of the model to measured tables, and their files
#   cli           the commands; apps: the executables' entry points
function(rb_layer folder)
  cmake_parse_arguments(L "" "" "LINKS;PRIVATE" ${ARGN})
  set(inc ${CMAKE_BINARY_DIR}/layers/${folder})
  file(MAKE_DIRECTORY ${inc})
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/src/${folder} ${inc}/${folder} SYMBOLIC)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${folder}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX ".*/cli/cmd_fit\\.cpp$")  # compiled into each executable (see below)
  if(NOT ROADBRDF_MPI)
    list(FILTER srcs EXCLUDE REGEX ".*/parallel/ranks_mpi\\.cpp$")  # the MPI build's RankSession
  endif()
  add_library(rb_${folder} STATIC ${srcs})
  target_include_directories(rb_${folder} PUBLIC ${inc})
  target_link_libraries(rb_${folder} PUBLIC ${L_LINKS} PRIVATE ${L_PRIVATE})
endfunction()

# OpenMP from GCC's static libgomp where there is one, so that parallel/threads.cpp can shorten libgomp's spinning
# waits before the library reads its settings (at its start, once): see the comment there. Any other compiler
# (the fuzz build's clang) links its own runtime as it is.
set(_rb_openmp OpenMP::OpenMP_CXX)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libgomp.a OUTPUT_VARIABLE _gomp_a
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(IS_ABSOLUTE "${_gomp_a}" AND EXISTS "${_gomp_a}")
    find_package(Threads REQUIRED)
    add_library(rb_openmp INTERFACE)
    target_compile_options(rb_openmp INTERFACE ${OpenMP_CXX_FLAGS})
    target_compile_definitions(rb_openmp INTERFACE ROADBRDF_STATIC_LIBGOMP=1)
    target_link_libraries(rb_openmp INTERFACE ${_gomp_a} Threads::Threads ${CMAKE_DL_LIBS})
    set(_rb_openmp rb_openmp)
    message(STATUS "OpenMP: static ${_gomp_a}")
  endif()
endif()
if(ROADBRDF_MPI)
  rb_layer(parallel LINKS ${_rb_openmp} MPI::MPI_CXX)
  target_compile_definitions(rb_parallel PRIVATE ROADBRDF_MPI=1)
else()
  rb_layer(parallel LINKS ${_rb_openmp})
endif()
rb_layer(storage LINKS hdf5_c)
rb_layer(model)
rb_layer(integrate LINKS rb_model rb_parallel)
rb_layer(scatter LINKS rb_model rb_parallel)
rb_layer(grids LINKS rb_integrate rb_scatter)
rb_layer(road LINKS rb_grids)
rb_layer(scene LINKS rb_grids nlohmann_json::nlohmann_json PRIVATE rb_generated rb_storage fmt::fmt)
rb_layer(plan LINKS rb_scene fmt::fmt PRIVATE rb_generated)
rb_layer(io_in LINKS rb_grids rb_road rb_scene rb_storage fmt::fmt nlohmann_json::nlohmann_json PRIVATE rb_generated)
rb_layer(io_out LINKS rb_plan rb_road rb_storage fmt::fmt PRIVATE rb_generated ZLIB::ZLIB)
rb_layer(cli LINKS rb_io_in rb_io_out CLI11::CLI11 fmt::fmt PRIVATE rb_generated)
# The dense-grid kernel calls sqrt on non-negative arguments only and sees finite values only (its caller
# guarantees both); telling the compiler so lets it vectorise the loop (minpd, sqrtpd). Nothing else in the
# file tests for NaN or infinity.
set_source_files_properties(src/grids/brdf_grid.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffinite-math-only;-fno-signed-zeros")
set_source_files_properties(src/grids/brdf_grid4d.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffinite-math-only;-fno-signed-zeros")
# The rough-albedo kernel of Gaussian slopes: sqrt of non-negative arguments only, no FP exceptions relied on
# (-fno-trapping-math lets GCC if-convert its selects, so that the loop vectorises).
set_source_files_properties(src/integrate/rough_albedo_gaussian_kernel.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")

set(ROADBRDF_LIBS rb_cli)
if(Ceres_FOUND)
  rb_layer(fit LINKS rb_io_out Ceres::ceres PRIVATE rb_generated)
  list(APPEND ROADBRDF_LIBS rb_fit)
endif()

# The executables (src/apps). `roadbrdf` itself does not link Ceres: its dependency tree (SuiteSparse, BLAS, LAPACK,
# glog, ~25 shared libraries) costs ~10 ms at every process start, a fifth of the r-table budget. `roadbrdf fit`
# runs the companion executable `roadbrdf-fit` (the same command line, with the fit) found beside it. Only
# cli/cmd_fit.cpp differs between the two (ROADBRDF_HAVE_FIT).
set(CLI_FIT_SOURCE ${CMAKE_SOURCE_DIR}/src/cli/cmd_fit.cpp)
add_executable(roadbrdf src/apps/roadbrdf.cpp ${CLI_FIT_SOURCE})
target_link_libraries(roadbrdf PRIVATE rb_cli rb_generated)
if(TARGET rb_fit)
  add_executable(roadbrdf-fit src/apps/roadbrdf.cpp ${CLI_FIT_SOURCE})
  target_link_libraries(roadbrdf-fit PRIVATE rb_cli rb_fit rb_generated)
  target_compile_definitions(roadbrdf-fit PRIVATE ROADBRDF_HAVE_FIT=1)
  add_dependencies(roadbrdf roadbrdf-fit)
endif()

# The explicit height-field ray tracer is a separate tool (independent check of the statistics).
if(FFTW3_FOUND)
  rb_layer(heightfield LINKS rb_model rb_parallel PkgConfig::FFTW3)
  # No test runs the tracer itself (tests/heightfield checks its library): the sanitizer build leaves it out.
  if(ROADBRDF_SANITIZE)
    set(_tracer_exclude EXCLUDE_FROM_ALL)
  endif()
  add_executable(heightfield-trace ${_tracer_exclude} src/apps/heightfield_trace.cpp)
  target_link_libraries(heightfield-trace PRIVATE rb_heightfield rb_scatter CLI11::CLI11 fmt::fmt)
  list(APPEND ROADBRDF_LIBS rb_heightfield)
endif()

# Compile time (CI budget): the command line, the scene parser and the tests of the I/O, CLI, plan and fit layers
# spend their compile time in CLI11, nlohmann-json and valijson templates and none of their run time in
# arithmetic; they are optimised less (-O1; -O0 under the sanitizers), which halves their compile time and costs
# nothing measurable at run time. The numerical layers keep -O3.
file(GLOB _light_sources CONFIGURE_DEPENDS src/scene/*.cpp src/cli/*.cpp src/apps/roadbrdf.cpp src/io_in/road_description.cpp
     tests/io/test_*.cpp tests/cli/test_*.cpp tests/road/test_*.cpp
     tests/plan/test_*.cpp tests/fit/test_*.cpp)
set(_light_level "")
if(ROADBRDF_SANITIZE)
  set(_light_level "-O0")
elseif(CMAKE_BUILD_TYPE STREQUAL "Release")
  set(_light_level "-O1")
endif()
if(_light_level)
  set_source_files_properties(${_light_sources} PROPERTIES COMPILE_OPTIONS "${_light_level}")
  # The command line as a whole target (its unity batches below take the flags of their target).
  target_compile_options(rb_cli PRIVATE ${_light_level})
endif()
# CLI11 is header-only in Debian, and every file that registers options compiles its App and Option code again
# (~8 s each at -O1); the command line's files are therefore compiled in a few unity batches instead of one by one.
set_target_properties(rb_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)

# Tests: every tests/**/test_*.cpp is its own executable and its own ctest entry.
enable_testing()
add_library(rb_doctest_main OBJECT tests/doctest_main.cpp)
target_link_libraries(rb_doctest_main PUBLIC doctest::doctest)
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS tests/test_*.cpp tests/*/test_*.cpp)
if(NOT TARGET rb_fit)
  list(FILTER TEST_SOURCES EXCLUDE REGEX ".*/tests/fit/.*")  # the fit needs Ceres
endif()
foreach(test_src ${TEST_SOURCES})
  file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR}/tests ${test_src})
  string(REGEX REPLACE "\\.cpp$" "" name ${rel})
  string(REPLACE "/" "_" name ${name})
  add_executable(${name} ${test_src} $<TARGET_OBJECTS:rb_doctest_main>)
  target_link_libraries(${name} PRIVATE ${ROADBRDF_LIBS} doctest::doctest)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
      ROADBRDF_BINARY="$<TARGET_FILE:roadbrdf>"
      ROADBRDF_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp"
      ROADBRDF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(${name} roadbrdf)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()

# The layer rule, checked: a probe compiled with the include rules of one layer that includes a header of a layer
# above it (or of a sibling) must fail to compile; a control probe that includes a lower layer's header must not.
set(_probes)
foreach(pair "model;parallel;parallel/threads.h" "integrate;grids;grids/rtable.h" "grids;scene;scene/scene.h"
             "scene;plan;plan/job.h" "plan;io_out;io_out/result_file.h" "io_in;io_out;io_out/result_file.h"
             "road;scene;scene/scene.h" "road;io_in;io_in/rtable_formats.h"
             "io_out;cli;cli/common.h" "control;model;model/embrechts.h")
  list(GET pair 0 lower)
  list(GET pair 1 upper)
  list(GET pair 2 header)
  if(lower STREQUAL "control")
    set(probe control)
    set(lower integrate)
  else()
    set(probe ${lower}_includes_${upper})
    list(APPEND _probes ${probe})
  endif()
  file(WRITE ${CMAKE_BINARY_DIR}/layer_probes/${probe}.cpp "#include \"${header}\"\n")
  add_library(layer_probe_${probe} OBJECT EXCLUDE_FROM_ALL ${CMAKE_BINARY_DIR}/layer_probes/${probe}.cpp)
  target_link_libraries(layer_probe_${probe} PRIVATE rb_${lower})
endforeach()
add_test(NAME layers_upward_includes_fail
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} "-DPROBES=${_probes}"
                 -P ${CMAKE_SOURCE_DIR}/tests/layers/check_layers.cmake)
set_tests_properties(layers_upward_includes_fail PROPERTIES RESOURCE_LOCK build_tree)

# Python tests read our files with an independent reader (h5py from Debian).
file(GLOB PY_TESTS CONFIGURE_DEPENDS tests/python/test_*.py tests/hostile/test_*.py)
foreach(py ${PY_TESTS})
  get_filename_component(pyname ${py} NAME_WE)
  add_test(NAME py_${pyname} COMMAND /usr/bin/python3 ${py} $<TARGET_FILE:roadbrdf> ${CMAKE_SOURCE_DIR}
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()

# Micro-benchmarks (Google Benchmark, optional): every bench/bench_*.cpp is its own executable, built by the target
# `benchmarks` (make bench) and not by default: no test needs them, and CI's build time is budgeted.
find_package(benchmark QUIET)
if(benchmark_FOUND AND NOT ROADBRDF_SANITIZE AND NOT ROADBRDF_FUZZ)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.cpp)
  add_custom_target(benchmarks)
  foreach(bench_src ${BENCH_SOURCES})
    get_filename_component(bench_name ${bench_src} NAME_WE)
    add_executable(${bench_name} EXCLUDE_FROM_ALL ${bench_src})
    target_link_libraries(${bench_name} PRIVATE ${ROADBRDF_LIBS} benchmark::benchmark)
    add_dependencies(benchmarks ${bench_name})
  endforeach()
endif()

# Under the sanitizers every test runs, and tests whose cost is in sheer size read ROADBRDF_SANITIZER_BUILD
# (tests/test_support.h: rbtest::sanitizer_build()) to use reduced sizes; the roadbrdf binary they start is the
# instrumented one, so the Python tests exercise it too.
if(ROADBRDF_SANITIZE)
  get_property(all_tests DIRECTORY PROPERTY TESTS)
  set_tests_properties(${all_tests} PROPERTIES ENVIRONMENT
      "ROADBRDF_SANITIZER_BUILD=1;ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:halt_on_error=1;UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=${CMAKE_SOURCE_DIR}/tests/sanitizer/ubsan.supp")
endif()

if(ROADBRDF_FUZZ)
  file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS tests/fuzz/fuzz_*.cpp)
  foreach(fuzz_src ${FUZZ_SOURCES})
    get_filename_component(fuzz_name ${fuzz_src} NAME_WE)
    add_executable(${fuzz_name} ${fuzz_src})
    target_link_libraries(${fuzz_name} PRIVATE rb_io_in rb_io_out rb_scene)
    target_include_directories(${fuzz_name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/fuzz)
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
