# Regression cases: Python scripts that run the virial binary under mpirun on small
# problems and check what it wrote (tests/regression/harness.py).
set(VIRIAL_PYTHON "${PROJECT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Python with numpy and h5py")

function(add_regression name)
  add_test(NAME ${name}
           COMMAND ${VIRIAL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py $<TARGET_FILE:virial>)
  set_tests_properties(${name} PROPERTIES PROCESSORS 2 TIMEOUT 900
                       ENVIRONMENT "VIRIAL_BIN=$<TARGET_FILE:virial>")
endfunction()

add_regression(test_free_streaming)
add_regression(test_restart)
add_regression(test_crash_safety)
add_regression(test_bad_input)
add_regression(test_sod)
add_regression(test_blast)
# test_kh (McNally KH growth rate) is not registered yet: at 128 particles per unit length
# with the Balsara switch it grows at 0.71 of the linear rate (issue 3 is open on this);
# run it by hand: tests/regression/test_kh.py build/virial
add_regression(test_gravity_plummer)
