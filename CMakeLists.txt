cmake_minimum_required(VERSION 3.25)
# RelWithDebInfo with line tables only (-g1): backtraces, perf and sanitizer reports still name
# file and line, and a cold build is about a third faster than with -g (a 33.6 s unity batch took
# 22.3 s, its object 4.7 MB instead of 36 MB). For variables in gdb, configure with
# -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g -DNDEBUG" or build Debug. Set before project(), whose
# own default does not override a value already in the cache.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "Flags for RelWithDebInfo builds")
project(parapick VERSION 0.1.0 DESCRIPTION "Eye-in-hand parallelogram pick-and-place daemon" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PARAPICK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PARAPICK_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(PARAPICK_WERROR "Treat compiler warnings as errors" OFF)
set(PARAPICK_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined (empty: none)")
set(PARAPICK_UBSAN_SKIP "alignment,null" CACHE STRING
  "UndefinedBehaviorSanitizer checks left out when 'undefined' is sanitized (empty: none)")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# A Debian system's layout by default (binaries in /usr/bin, configuration in /etc/parapick), so the
# installed unit file and the package agree.
if(CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT)
  set(CMAKE_INSTALL_PREFIX /usr CACHE PATH "Install prefix" FORCE)
endif()
include(GNUInstallDirs)
include(cmake/ParapickTargets.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio OPTIONAL_COMPONENTS aruco)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(lib)
add_subdirectory(drivers)
add_subdirectory(app)

if(PARAPICK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PARAPICK_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Installing: the binaries (app/), the systemd unit and sysusers file, example configuration, docs.
configure_file(systemd/parapick.service.in ${PROJECT_BINARY_DIR}/systemd/parapick.service @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/systemd/parapick.service DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/systemd/system)
install(FILES systemd/parapick.sysusers.conf DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/sysusers.d RENAME parapick.conf)
install(FILES config/cell.yaml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/parapick)
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/parapick/examples)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# A Debian package: cpack -G DEB in the build directory (scripts/package.sh).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME parapick)
set(CPACK_PACKAGE_CONTACT "parapick maintainers <parapick@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Eye-in-hand parallelogram pick-and-place daemon (HIWIN, webcam)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the shared libraries' packages, found by dpkg-shlibdeps
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${PROJECT_SOURCE_DIR}/systemd/debian/conffiles;${PROJECT_SOURCE_DIR}/systemd/debian/postinst;${PROJECT_SOURCE_DIR}/systemd/debian/prerm;${PROJECT_SOURCE_DIR}/systemd/debian/postrm")
include(CPack)
