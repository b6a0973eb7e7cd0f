#include "core/Interrupt.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>

namespace granshear {

namespace {
std::atomic<int> received{0};
extern "C" void onInterrupt(int signal) {
    int none = 0;
    received.compare_exchange_strong(none, signal); // the first signal names the cause
}
} // namespace

void catchInterrupts() {
    struct sigaction sa {};
    sa.sa_handler = onInterrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags =
        static_cast<int>(SA_RESTART | SA_RESETHAND); // SA_RESTART: no read or write cut short
    for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &sa, nullptr);
}

void ignoreFileSizeSignal() {
    std::signal(SIGXFSZ, SIG_IGN);
}

int interruptSignal() {
    return received.load();
}

const char* signalName(int signal) {
    switch (signal) {
    case SIGINT:
        return "SIGINT";
    case SIGTERM:
        return "SIGTERM";
    case SIGHUP:
        return "SIGHUP";
    }
    static char other[32];
    std::snprintf(other, sizeof other, "signal %d", signal);
    return other;
}

} // namespace granshear
