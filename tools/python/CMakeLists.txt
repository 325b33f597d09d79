# drl's Python module `drl` (pybind11; docs/python.md). Built when pybind11 and the Python
# development files are found (DRL_BUILD_PYTHON=AUTO), required with ON, skipped with OFF.
#
# Debian's pybind11, NumPy and pytest are packages of the system interpreter, so that is the
# one the module is built for unless Python3_EXECUTABLE says otherwise (a pyenv or conda
# python earlier on PATH would otherwise be picked and could not import NumPy).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(DRL_BUILD_PYTHON STREQUAL "ON")
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
else()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(STATUS "drl: Python module not built (needs pybind11-dev and python3-dev)")
    return()
  endif()
endif()

# NO_EXTRAS: no link-time optimisation (the localizers are already inlined per file; LTO only
# lengthens the link) and no strip (keeps line tables for backtraces).
pybind11_add_module(drl_python MODULE NO_EXTRAS module.cpp planar.cpp spatial.cpp align.cpp replay.cpp)
# One translation unit (unity build): the five files share most of what they compile (the
# configured localizers' interfaces, pybind11, Eigen), which is then compiled once.
set_target_properties(drl_python PROPERTIES OUTPUT_NAME drl UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
# The module is loaded into an interpreter that is not built with the sanitizers, so it links
# drl_warnings (never drl_project_options): same warnings, no ASan / UBSan.
target_link_libraries(drl_python PRIVATE drl drl_io drl_configured_plain drl_replay_plain drl_tooling
                                         drl_warnings)
if(TARGET drl::pcl)
  target_link_libraries(drl_python PRIVATE drl::pcl)
  target_compile_definitions(drl_python PRIVATE DRL_PYTHON_HAVE_PCL=1)
endif()
# pybind11's headers are not -Wpedantic clean in every version: treat them as system headers.
target_include_directories(drl_python SYSTEM PRIVATE ${pybind11_INCLUDE_DIRS})

# Installed where the prefix's interpreter looks (Debian: <prefix>/lib/python3.X/dist-packages,
# on sys.path for /usr/local); override with DRL_PYTHON_INSTALL_DIR.
set(DRL_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the drl Python module (relative to the prefix)")
install(TARGETS drl_python LIBRARY DESTINATION ${DRL_PYTHON_INSTALL_DIR})
set(DRL_PYTHON_MODULE_DIR $<TARGET_FILE_DIR:drl_python> PARENT_SCOPE)
set(DRL_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
