# The Python client package (client/python, mspddp_planner): installed into a virtual environment
# with README.md's commands, then its pytest tests against real mspddp-server processes on
# 127.0.0.1 (plaintext, TLS and mutual TLS). The tests import the installed package, not the
# sources (--require-installed).
set(pyclient_venv ${CMAKE_CURRENT_BINARY_DIR}/venv)
add_test(NAME pyclient_install
  COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/install.sh ${pyclient_venv}
    ${PROJECT_SOURCE_DIR}/client/python)
set_tests_properties(pyclient_install PROPERTIES TIMEOUT 120 FIXTURES_SETUP pyclient_venv
  ENVIRONMENT "PIP_DISABLE_PIP_VERSION_CHECK=1;PIP_NO_CACHE_DIR=1")
add_test(NAME pyclient_pytest
  COMMAND ${pyclient_venv}/bin/python -I -B -m pytest -p no:cacheprovider -q -rA
    ${PROJECT_SOURCE_DIR}/client/python/tests
    --server $<TARGET_FILE:mspddp-server>
    --missions ${PROJECT_SOURCE_DIR}/examples/missions
    --make-certs ${PROJECT_SOURCE_DIR}/deploy/make_certs.sh
    --require-installed
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(pyclient_pytest PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED pyclient_venv)
