/* A printf-style FMI 2.0 logger for the robustness tests (issue 6).
 *
 * It formats each message exactly as FMPy's native proxy does (vsnprintf of the message and the
 * variadic arguments into a 2048-byte buffer, FMPy native/src/logging/logging.c) and appends
 * "[category] text\n" to the sink given as the instance's componentEnvironment. A logger call
 * with a foreign componentEnvironment, or with a NULL instance name, category or message, is a
 * bug of the FMU that the tests must see, so it aborts the process.
 *
 * Compiled by the Rust tests into a shared object and dlopened (no build script), and included
 * by the C test programs. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ROBUST_SINK_MAGIC 0x5ab5ab5aUL
#define ROBUST_SINK_TEXT 16384

/* Where the messages of one instance go; the same layout as `Sink` in tests/robust/fmi2.rs. */
typedef struct {
    unsigned long magic;   /* ROBUST_SINK_MAGIC, checked on every call */
    unsigned long count;   /* messages received */
    int worst;             /* largest status seen */
    int pad;
    size_t len;            /* bytes used in text (text stays NUL-terminated) */
    char text[ROBUST_SINK_TEXT];
} robust_sink;

void robust_logger(void *env, const char *instance, int status, const char *category,
                   const char *message, ...) {
    robust_sink *s = env;
    char line[2048];
    va_list ap;
    int n;
    if (!s || s->magic != ROBUST_SINK_MAGIC || !instance || !category || !message) {
        fprintf(stderr, "robust_logger: bad call (env %p, instance %p, category %p, message %p)\n",
                env, (const void *)instance, (const void *)category, (const void *)message);
        abort();
    }
    va_start(ap, message);
    n = vsnprintf(line, sizeof line, message, ap);
    va_end(ap);
    if (n < 0) {
        fprintf(stderr, "robust_logger: vsnprintf failed on '%s'\n", message);
        abort();
    }
    s->count++;
    if (status > s->worst) s->worst = status;
    if (s->len + 1 < ROBUST_SINK_TEXT) {
        int w = snprintf(s->text + s->len, ROBUST_SINK_TEXT - s->len, "[%s] %s\n", category, line);
        if (w > 0) {
            s->len += (size_t)w;
            if (s->len >= ROBUST_SINK_TEXT) s->len = ROBUST_SINK_TEXT - 1;
        }
    }
}
