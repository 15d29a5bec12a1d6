# The clients of clients/ against a real fftuned. Python: Debian's python3 (standard library
# only), its unittest suite with the lab-loop example, and `pip install` offline into a scratch
# directory (python3-pip, -setuptools, -wheel: fftune.sh PACKAGES).
if(FFTUNE_SYSTEM_PYTHON3)
  add_test(NAME clients.python
           COMMAND ${FFTUNE_SYSTEM_PYTHON3} -m unittest discover -s ${PROJECT_SOURCE_DIR}/clients/python/tests -v)
  set_tests_properties(clients.python PROPERTIES LABELS clients TIMEOUT 300 ENVIRONMENT "FFTUNED=$<TARGET_FILE:fftuned>")
  add_test(NAME clients.python_install
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/pip_install_test.sh ${FFTUNE_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/clients/python)
  set_tests_properties(clients.python_install PROPERTIES LABELS clients TIMEOUT 300)
else()
  message(STATUS "client tests skipped: /usr/bin/python3 missing (./fftune.sh test installs it)")
endif()

# MATLAB: clients/matlab/tests/run_tests.m under GNU Octave (octave, curl: fftune.sh PACKAGES) —
# a daemon of its own, the lab-loop example and the refusals a rig script meets. It answers 77
# (skipped) when FFTUNED is not set.
find_program(FFTUNE_OCTAVE NAMES octave-cli octave)
if(FFTUNE_OCTAVE)
  add_test(NAME clients.matlab
           COMMAND ${FFTUNE_OCTAVE} --no-gui --no-window-system --no-history --norc --quiet --eval "exit(run_tests())"
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/clients/matlab/tests)
  set_tests_properties(clients.matlab PROPERTIES LABELS clients TIMEOUT 300 SKIP_RETURN_CODE 77
                       ENVIRONMENT "FFTUNED=$<TARGET_FILE:fftuned>")
else()
  message(STATUS "clients.matlab skipped: GNU Octave (octave-cli) missing (./fftune.sh test installs it)")
endif()
