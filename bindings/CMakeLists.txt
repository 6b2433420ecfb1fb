# The pybind11 extension sins._core. Python (Interpreter + Development.Module, found by the top
# level) must be found before pybind11, or pybind11_add_module fails with "Unknown CMake command
# python_add_library".
if(NOT pybind11_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -m pybind11 --cmakedir
                  OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  set(pybind11_DIR ${_pybind11_dir})
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "sins: the Python module needs pybind11 >= 2.11, which was not found for "
          "${Python_EXECUTABLE} (pip install pybind11; or point pybind11_DIR at its CMake package). "
          "To configure without the Python module: -DSINS_BUILD_PYTHON=OFF.")
endif()

file(GLOB_RECURSE SINS_BIND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core ${SINS_BIND_SOURCES})
# Two unity groups (docs/architecture.md, "CI time"): GCC's front end spends ≈ 20 s instantiating
# each ErrorStateFilter layout and most of a small binding TU reading pybind11 and Eigen, so the
# three TUs that instantiate the 15-state filter (the aided replay, the aided covariance, the aided
# Monte Carlo) compile as one, and the others as a second but bind_trajectory.cpp (its file-local
# P is another type than bind_sensors.cpp's). The groups take 194 s and 123 s of one core (GCC 12), so
# the two build side by side.
set_target_properties(_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
foreach(_src IN LISTS SINS_BIND_SOURCES)
  if(_src MATCHES "/analysis/bind_(aided_replay|aided_covariance|montecarlo)\\.cpp$")
    set_source_files_properties(${_src} PROPERTIES UNITY_GROUP aided)
  elseif(NOT _src MATCHES "/bind_trajectory\\.cpp$")
    set_source_files_properties(${_src} PROPERTIES UNITY_GROUP rest)
  endif()
endforeach()
target_link_libraries(_core PRIVATE sins::sins sins_fast Threads::Threads)
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(_core PRIVATE SINS_VERSION="${PROJECT_VERSION}")

if(SKBUILD)
  install(TARGETS _core LIBRARY DESTINATION sins)
else()
  # In-tree importable package for ctest's pytest: build/python/sins = python/sins + _core.
  set(_pkg ${CMAKE_BINARY_DIR}/python/sins)
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_pkg})
  file(GLOB_RECURSE _py CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/python/sins
       ${PROJECT_SOURCE_DIR}/python/sins/*.py ${PROJECT_SOURCE_DIR}/python/sins/*.pyi
       ${PROJECT_SOURCE_DIR}/python/sins/py.typed ${PROJECT_SOURCE_DIR}/python/sins/data/*.json
       ${PROJECT_SOURCE_DIR}/python/sins/data/studies/*.toml)
  foreach(f ${_py})
    configure_file(${PROJECT_SOURCE_DIR}/python/sins/${f} ${_pkg}/${f} COPYONLY)
  endforeach()
  # A module moved or deleted in python/sins must not stay importable from the build's copy.
  file(GLOB_RECURSE _copied RELATIVE ${_pkg} ${_pkg}/*.py ${_pkg}/*.pyi)
  foreach(f ${_copied})
    if(NOT f IN_LIST _py)
      file(REMOVE ${_pkg}/${f})
    endif()
  endforeach()
endif()
