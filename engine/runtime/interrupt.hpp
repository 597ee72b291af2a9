// interrupt.hpp: SIGINT, SIGTERM and SIGUSR1 ask the run to stop (finish the step, checkpoint,
// exit with run_interrupted_status).  SIGUSR1 is what a batch system sends before the time
// limit (Slurm: --signal=USR1@seconds).  A second SIGINT or SIGTERM ends the process at once.
#pragma once

namespace runtime {

inline constexpr int run_interrupted_status = 75;   // EX_TEMPFAIL: resume with --resume

void watch_interrupts();
bool interrupt_requested();
int interrupt_signal();   // the signal received, 0 if none

}  // namespace runtime
