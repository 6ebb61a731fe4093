# The C++ control-loop example of libstiffness, built against an installed
# package:
#   cargo xtask capi --prefix /opt/stiffness
#   cmake -S examples/cpp -B build -DCMAKE_PREFIX_PATH=/opt/stiffness -DCMAKE_BUILD_TYPE=Release
#   cmake --build build
#   build/control_loop run/model.cbor --gains run-gains
cmake_minimum_required(VERSION 3.16)
project(stiffness_control_loop LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(stiffness 0.1 REQUIRED)

set(warnings -Wall -Wextra -Wpedantic -Werror)

# The header is valid strict C99 as well as C++17.
add_library(header_check OBJECT header_check.c)
set_target_properties(header_check PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(header_check PRIVATE ${warnings})
target_link_libraries(header_check PRIVATE stiffness::stiffness)

# The allocator shim must not be compiled as calls to the built-ins.
add_library(malloc_count OBJECT malloc_count.c)
target_compile_options(malloc_count PRIVATE -fno-builtin -Wall -Wextra -Werror)

foreach(variant IN ITEMS shared static)
  if(variant STREQUAL "shared")
    set(name control_loop)
    set(lib stiffness::stiffness)
  else()
    set(name control_loop_static)
    set(lib stiffness::stiffness_static)
  endif()
  add_executable(${name} control_loop.cpp $<TARGET_OBJECTS:malloc_count>)
  target_compile_options(${name} PRIVATE ${warnings})
  target_link_libraries(${name} PRIVATE ${lib})
  # Export malloc & co. from the executable so that the shared library's
  # calls bind to the counting shim.
  set_target_properties(${name} PROPERTIES ENABLE_EXPORTS ON)
endforeach()
