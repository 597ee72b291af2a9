#include "engine/runtime/interrupt.hpp"

#include <csignal>
#include <initializer_list>

namespace runtime {

namespace {

volatile std::sig_atomic_t received = 0;

extern "C" void on_signal(int signal)
{
    if (received != 0 && signal != SIGUSR1) {
        std::signal(signal, SIG_DFL);
        std::raise(signal);
        return;
    }
    received = signal;
}

}  // namespace

void watch_interrupts()
{
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    for (int s : {SIGINT, SIGTERM, SIGUSR1}) sigaction(s, &action, nullptr);
}

bool interrupt_requested() { return received != 0; }

int interrupt_signal() { return received; }

}  // namespace runtime
