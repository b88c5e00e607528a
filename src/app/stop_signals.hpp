// SIGINT and SIGTERM routed to a handler for the life of a scope (a run, a sweep), the previous
// handlers put back at its end: both commands stop cleanly on either signal.
#pragma once
#include <signal.h>

namespace granflow::app {

class StopSignals {
  public:
    explicit StopSignals(void (*handler)(int)) {
        struct sigaction sa {};
        sa.sa_handler = handler;
        sigaction(SIGINT, &sa, &old_int_);
        sigaction(SIGTERM, &sa, &old_term_);
    }
    ~StopSignals() {
        sigaction(SIGINT, &old_int_, nullptr);
        sigaction(SIGTERM, &old_term_, nullptr);
    }
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

  private:
    struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace granflow::app
