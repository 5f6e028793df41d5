// GoogleTest entry point under MPI: every rank runs every test (parallel components
// check that all rank counts agree); only rank 0 prints, and the exit code is the
// logical OR over ranks so that a failure on any rank fails the run.
#include <gtest/gtest.h>
#include <mpi.h>

#include "virial/core/communicator.hpp"
#include "virial/core/log.hpp"

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  int local_failed = 0;
  {
    const virial::Communicator world;  // the components' log lines from rank 0 only, as in a run
    virial::log::set_communicator(&world);
    local_failed = RUN_ALL_TESTS() != 0 ? 1 : 0;
    virial::log::set_communicator(nullptr);
  }
  int any_failed = 0;
  MPI_Allreduce(&local_failed, &any_failed, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return any_failed;
}
