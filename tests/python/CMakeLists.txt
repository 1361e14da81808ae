# `import flocke` under pytest (Debian's python3-pytest), each file against its own real
# flocke-server, beside the C++ programs it is checked against. Label: python.
set(python_tests test_brains test_brain_step test_sessions test_jobs test_errors test_ab_example)
foreach(name IN LISTS python_tests)
  add_test(NAME python.${name}
           COMMAND ${FLOCKE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${FLOCKE_PYTHON_PATH};FLOCKE_BIN=${PROJECT_BINARY_DIR}/bin;FLOCKE_COMMAND_TRACE_BINARY=$<TARGET_FILE:flocke-command-trace>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
