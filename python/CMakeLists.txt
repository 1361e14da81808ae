# `import flocke`: the native module (pybind11 over libflocke-client and core) and the
# package's Python files, put together in build/python/flocke so that
# PYTHONPATH=build/python python3 imports it. Built for Debian's /usr/bin/python3, whose
# python3-numpy and python3-pandas it uses (a python3 earlier on PATH may lack them).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
# No link-time optimisation of the module (pybind11 adds it unless this is set): the C++
# it binds is the same static libraries as the programs', and the link stays quick.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
find_package(pybind11 2.10 REQUIRED CONFIG)

pybind11_add_module(flocke_python MODULE native/module.cpp native/errors.cpp
  native/records.cpp native/frame_table.cpp native/state_bindings.cpp
  native/brain_bindings.cpp native/client_bindings.cpp)
set_target_properties(flocke_python PROPERTIES OUTPUT_NAME _native
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/flocke)
target_link_libraries(flocke_python PRIVATE flocke_client flocke_session_replay flocke_core
  flocke_proto)

# The Python files are linked, not copied, so an edit needs no rebuild.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/python/flocke)
foreach(file __init__.py records.py frames.py)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/flocke/${file}
       ${PROJECT_BINARY_DIR}/python/flocke/${file} SYMBOLIC)
endforeach()
set(FLOCKE_PYTHON_PATH ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)
set(FLOCKE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
