/* signals.c -- an interrupted program removes its temporary output files
 * (signals.h; the files are those of base/atomic.c's writer). */
#include "signals.h"
#include "base/atomic.h"

#include <signal.h>
#include <string.h>

/* Every signal whose default action ends the process and that a handler
 * may catch (not the faults, which belong to the sanitizers): the
 * temporary output file is removed first, then the signal kills as it
 * would have. */
static const int fatal_signals[] = {
    SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2, SIGALRM, SIGPIPE, SIGVTALRM, SIGPROF,
    SIGXCPU, SIGXFSZ,
#ifdef SIGPWR
    SIGPWR,
#endif
#ifdef SIGSTKFLT
    SIGSTKFLT,
#endif
#ifdef SIGPOLL
    SIGPOLL,
#endif
};

static void on_signal(int sig)
{
    um_atomic_cleanup_all();
    signal(sig, SIG_DFL);
    raise(sig);       /* delivered, by the default action, when the handler returns */
}

/* A signal ignored by whoever started umbra (nohup, a shell's background
 * job) stays ignored. */
void um_cli_catch_fatal_signals(void)
{
    for (size_t i = 0; i < sizeof fatal_signals / sizeof fatal_signals[0]; i++) {
        struct sigaction old, sa;
        if (sigaction(fatal_signals[i], NULL, &old) != 0 || old.sa_handler == SIG_IGN) continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigfillset(&sa.sa_mask);
        sigaction(fatal_signals[i], &sa, NULL);
    }
}

