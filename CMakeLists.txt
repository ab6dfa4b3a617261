cmake_minimum_required(VERSION 3.25)
project(luxpose VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)

# Sanitizer builds (scripts/sanitize): every target with ASan and UBSan. The fuzzing
# build (clang) is one too, and adds the libFuzzer harnesses.
option(LUXPOSE_SANITIZE "instrument everything with AddressSanitizer and UBSan" OFF)
option(LUXPOSE_FUZZ "build the libFuzzer harnesses in fuzz/ (clang)" OFF)
# The sanitizer build leaves the benchmarks out: their figures mean nothing there.
option(LUXPOSE_BENCH "build the benchmarks in bench/ and their smoke test" ON)
if(LUXPOSE_SANITIZE OR LUXPOSE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(apriltag CONFIG REQUIRED)

include_directories(${PROJECT_SOURCE_DIR})

# The build's identity, recorded in every model version it trains.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE LUXPOSE_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT LUXPOSE_GIT)
  set(LUXPOSE_GIT unknown)
endif()
set(LUXPOSE_BUILD "luxpose ${PROJECT_VERSION} (${LUXPOSE_GIT})")

add_library(luxpose_common common/status.cc)

add_subdirectory(proto)
add_subdirectory(model)
add_subdirectory(formats)
add_subdirectory(vision)
add_subdirectory(answers)
add_subdirectory(storage)
add_subdirectory(wire)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(rig)
if(LUXPOSE_BENCH)
  add_subdirectory(bench)
endif()

if(LUXPOSE_FUZZ)
  add_subdirectory(fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
