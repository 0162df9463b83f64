# Per-target build settings: every parapick target calls parapick_target_defaults() so that the
# warnings and sanitizers are a property of our targets, never of the imported ones.

if(PARAPICK_SANITIZE)
  string(REPLACE "," ";" _parapick_sanitizers "${PARAPICK_SANITIZE}")
endif()

# Unity builds: the files of a target compiled in batches of 8, so the inline code of the heavy
# headers (Asio, CLI11, spdlog, fmt, Eigen) is parsed and generated once per batch, not once per
# file. A cold build of the tree took 1111 s of compiler time, 690 s so (bench/RESULTS.md, "The
# test command"). OFF for quick rebuilds of one file while iterating, and to check that every file
# includes what it uses.
option(PARAPICK_UNITY "Compile each target's files in batches (unity build)" ON)

function(parapick_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES UNITY_BUILD ${PARAPICK_UNITY})
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(PARAPICK_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
    # GCC 12's flow-based warnings misjudge std::string's small buffer after inlining, and whether
    # they fire depends on things outside the code: with precompiled headers, `std::string(DIR) +
    # "/"` was reported out of bounds once the checkout's path had 15 characters or more (CI failed
    # in a folder whose name was longer than ours). They stay warnings, printed; they do not fail
    # the build. AddressSanitizer, in the test command, catches the real out-of-bounds accesses.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      target_compile_options(${target} PRIVATE -Wno-error=array-bounds -Wno-error=stringop-overflow
        -Wno-error=stringop-overread -Wno-error=restrict)
    endif()
  endif()
  if(PARAPICK_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${PARAPICK_SANITIZE} -fno-omit-frame-pointer)
    if("undefined" IN_LIST _parapick_sanitizers)
      target_compile_options(${target} PRIVATE -fno-sanitize-recover=undefined)
      # The null and alignment checks instrument every pointer access: with them, UBSan doubled
      # the compile time of ASan alone (51 s against 25 s for the detector's batch; 30 s without
      # these two). On x86 a misaligned access is not a fault, and AddressSanitizer reports a null
      # dereference as a SEGV on address 0 with its stack. PARAPICK_UBSAN_SKIP="" keeps them all.
      if(PARAPICK_UBSAN_SKIP)
        target_compile_options(${target} PRIVATE -fno-sanitize=${PARAPICK_UBSAN_SKIP})
      endif()
    endif()
    if("thread" IN_LIST _parapick_sanitizers)
      # TSan does not model std::atomic_thread_fence (GCC's -Wtsan). Asio puts one around each
      # handler; its mutexes, which TSan does see, already order what the handlers share.
      target_compile_definitions(${target} PRIVATE BOOST_ASIO_DISABLE_FENCED_BLOCK)
    endif()
    target_link_options(${target} PUBLIC -fsanitize=${PARAPICK_SANITIZE})
  endif()
endfunction()

# Precompiled headers: only for the test executables (tests/CMakeLists.txt), which share their
# flags and all parse GoogleTest, gmock, Eigen and OpenCV's core: a batch of sequencer tests took
# 11.5 s with it, 15.4 s without. The app's header (CLI11, Asio, spdlog) made its batches slower
# (17.2 s against 12.3 s): GCC generated code for what the header defined in every one of them.
# PARAPICK_PCH=OFF checks that every file still includes what it uses.
option(PARAPICK_PCH "Precompile the heavy third-party headers of the tests" ON)
set(PARAPICK_PCH_COMMON <string> <vector> <map> <memory> <optional> <functional> <filesystem> <chrono> <mutex>
  <fmt/format.h> <Eigen/Geometry> <opencv2/core.hpp>)
function(parapick_precompile target)
  if(PARAPICK_PCH)
    target_precompile_headers(${target} PRIVATE ${PARAPICK_PCH_COMMON} ${ARGN})
  endif()
endfunction()

# The simulated camera's renderer and the camera model are where the tests spend their time (perf,
# a learned-correction test in the release build: 80 % in Renderer::render, its value noise and
# CameraModel::distort_normalised). The sanitizer builds compile everything at -O1, where Eigen's
# small fixed-size products are not inlined; these targets get -O2 there, instrumented all the same.
#
# SINGLE_THREADED names the files of the target that are pure computation on data the caller owns
# (the detector, the renderer): ThreadSanitizer does not instrument them. It finds races between
# threads, and these files start none and keep no state between calls; what hands their data from
# one thread to another (the world's mutex, the frame grabber, the sequencer) stays instrumented.
# Instrumented, they were most of the daemon tests' time under TSan (serve_basic 287 s of a
# 6-minute stage, against 52 s in the release build). AddressSanitizer still checks them.
# The caveat: an inline function these files emit out of line (a std::string or shared_ptr helper)
# may be the copy the linker keeps for the whole program, and TSan does not see its accesses and
# atomics. The program's own objects come first on every link line, so their instrumented copies
# usually win; a false report from it would fail the stage loudly. A no_sanitize attribute per
# function was not tried: GCC's inliner refuses callees whose sanitizer attributes differ from the
# caller's, so the hot loops would likely call Eigen out of line.
#
# FIXTURE names the files that are the other tests' fixture rather than what they test: the
# simulated camera's renderer. Neither ASan nor UBSan instruments them in this target (UBSan alone
# still cost a fifth of a sequencer test), and their own test executable compiles an instrumented
# copy of them (parapick_checked_copy), which its own objects put first on the link line. Instrumented, the renderer was most of the sanitizer stage's
# time (a two-cycle sequencer test: 36.7 s under ASan, 6-8 s in the release build; perf in the
# release build: 60 % of it in Renderer::expose and its value noise, 16 % in develop).
function(parapick_hot_code target)
  cmake_parse_arguments(H "" "" "SINGLE_THREADED;FIXTURE" ${ARGN})
  if(PARAPICK_SANITIZE)
    target_compile_options(${target} PRIVATE -O2)
    # A file with its own options is compiled on its own, outside the unity batches.
    if("thread" IN_LIST _parapick_sanitizers AND H_SINGLE_THREADED)
      set_source_files_properties(${H_SINGLE_THREADED} PROPERTIES COMPILE_OPTIONS -fno-sanitize=thread)
    endif()
    if("address" IN_LIST _parapick_sanitizers AND H_FIXTURE)
      set_source_files_properties(${H_FIXTURE} PROPERTIES COMPILE_OPTIONS -fno-sanitize=all)
    endif()
  endif()
endfunction()

# The instrumented copy of a FIXTURE file in the test executable that tests it (see above); no
# copy where nothing was left out. `files` are paths below the project's root.
function(parapick_checked_copy target)
  if(PARAPICK_SANITIZE AND "address" IN_LIST _parapick_sanitizers)
    list(TRANSFORM ARGN PREPEND "${PROJECT_SOURCE_DIR}/")
    target_sources(${target} PRIVATE ${ARGN})
    # In this directory the file has no options of its own: a unity batch would take it in.
    set_source_files_properties(${ARGN} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
endfunction()
