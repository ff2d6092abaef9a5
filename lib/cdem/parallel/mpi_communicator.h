#pragma once
// The processes of one run under mpirun or srun, as the world's Communicator. Only the app
// links this library; the world itself knows no MPI.
#include <memory>

#include "cdem/world/communicator.h"

namespace cdem::parallel {

/// The run's processes when a launcher started several (mpirun, mpiexec, srun); null for one
/// process, which then calls no MPI at all. Initialises MPI on the first call; it is
/// finalised at exit.
std::shared_ptr<Communicator> launchedProcesses();

/// Ends every process of the run with `code`, from any one of them: a fault that only one
/// rank saw would otherwise leave the others waiting in their next exchange.
[[noreturn]] void abortAll(int code);

}  // namespace cdem::parallel
