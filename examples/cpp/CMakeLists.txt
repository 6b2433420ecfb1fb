# Example consumer of sins. Standalone it finds the installed package (find_package(sins));
# inside the sins build it uses the in-tree target.
cmake_minimum_required(VERSION 3.18)
project(sins_examples LANGUAGES CXX)
if(NOT TARGET sins::sins)
  find_package(sins 0.1 CONFIG REQUIRED)
endif()
add_executable(sins_example_ideal_mode ideal_mode.cpp)
target_link_libraries(sins_example_ideal_mode PRIVATE sins::sins)
# The reference flight loop for hardware in the loop (docs/hil.md): POSIX sockets.
if(UNIX)
  add_executable(sins_example_flight_loop flight_loop.cpp)
  target_link_libraries(sins_example_flight_loop PRIVATE sins::sins)
  # The emulator's C++ pacer (docs/hil.md §3, `python -m sins emulate --pacer cpp`): POSIX sockets
  # and clocks only, no sins header (it sends the bytes the Python side encoded).
  add_executable(sins_example_imu_emulator imu_emulator.cpp)
  target_compile_features(sins_example_imu_emulator PRIVATE cxx_std_17)
endif()
