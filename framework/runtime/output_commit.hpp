// The one place a run's outputs are renamed into place. A forced exit on interrupt (the CLI's
// watchdog) waits while a commit is in progress, so that no run is left with some of its
// outputs new and some old.
#pragma once

#include <sensorflow/output_file.hpp>

#include <span>

namespace sensorflow::runtime {

/// OutputFile::commit_all, marked as in progress for the interrupt watchdog.
void publish_outputs(std::span<OutputFile* const> files);

/// True while any thread is inside publish_outputs(). Safe to call from a signal handler.
bool outputs_committing() noexcept;

} // namespace sensorflow::runtime
