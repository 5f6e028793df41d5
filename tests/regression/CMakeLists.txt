# regression tests: see add_regression below
