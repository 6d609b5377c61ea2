// Ctrl-C (SIGINT) and SIGTERM. The first signal asks the run to stop at its next chunk, which
// ends it with "interrupted" and no output. Where the process cannot get to that check (blocked
// opening a FIFO that has no writer, inside a block's final fit, in `response` or `inspect`), a
// watchdog thread ends it with exit code 130 one second after the signal; a second signal ends
// it at once. Both wait while a run's outputs are being renamed into place: until then every
// output is an unnamed temporary, so even the forced exit leaves no file and no temporary.
#pragma once

#include <atomic>

namespace sensorflow::cli {

/// Installs the handlers; `stop` is set by the first signal. Call once, before any work.
void install_interrupt_handling(std::atomic<bool>& stop);

} // namespace sensorflow::cli
