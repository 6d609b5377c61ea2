// `sensorflow batch` across machines on MPI (built when MPI is found; SENSORFLOW_WITH_MPI).
// Rank 0 plans the work and hands out one run at a time to whichever rank asks, so slow files
// do not leave ranks idle; it gathers every result and writes the summary. Failures stay
// isolated per run, as on one machine.
#pragma once

#include "runtime/batch.hpp"

namespace sensorflow::runtime::mpi {

/// True when the process was started by mpirun/srun with more than one rank (MPI is then
/// initialised and stays so until shutdown()).
bool started_under_mpi(int& argc, char**& argv);
int rank();
int size();
void shutdown();

/// Runs the batch over all ranks. Rank 0 returns every result in item order; other ranks
/// return an empty vector.
std::vector<ItemResult> run_batch_distributed(const BatchRequest& request,
                                              const std::vector<WorkItem>& items,
                                              const PluginRegistry& registry,
                                              const std::atomic<bool>* stop,
                                              BatchProgress& progress);

/// Results cross the wire as text: status, seconds, samples, figures, error.
std::string encode(const ItemResult& result);
ItemResult decode(const std::string& text);

} // namespace sensorflow::runtime::mpi
