/*
 * The C side of the orchestrator's FMI 2.0 callbacks.
 *
 * fmi2CallbackLogger is variadic (printf-style: `message` is a format string followed by its
 * arguments), and stable Rust cannot define a variadic function. This shim formats the message
 * with vsnprintf and hands the finished text to Rust (`orchestrator_log_message`, defined in
 * orchestrator/src/importer/callbacks.rs), which routes it to the `log` crate and remembers it in
 * the instance's logger context.
 *
 * Messages are never truncated silently: a message longer than the stack buffer is formatted a
 * second time into a heap buffer of the exact size; only when that allocation fails is the text
 * cut, and then it ends with a visible marker.
 *
 * allocateMemory/freeMemory are plain calloc/free, as the standard suggests.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* fmi2TypesPlatform.h "default" platform: fmi2ComponentEnvironment is void*, fmi2String is
 * const char*, fmi2Status is an enum (an int). */
typedef void *orchestrator_fmi2ComponentEnvironment;
typedef const char *orchestrator_fmi2String;
typedef int orchestrator_fmi2Status;

/* Defined in Rust. `message` is the formatted text (never NULL when called from here). */
extern void orchestrator_log_message(orchestrator_fmi2ComponentEnvironment env,
                                     orchestrator_fmi2String instanceName,
                                     orchestrator_fmi2Status status,
                                     orchestrator_fmi2String category,
                                     orchestrator_fmi2String message);

/* Size of the buffer on the stack: most FMU messages fit, so the common case allocates nothing. */
#define ORCHESTRATOR_LOG_STACK_BUFFER 1024

static const char TRUNCATED_MARKER[] = " [message truncated: out of memory]";

/* Formats `format` with `args` into `buffer` of `size` bytes; on overflow, ends the buffer with
 * TRUNCATED_MARKER so that the cut is visible. */
static void format_or_mark_truncated(char *buffer, size_t size, const char *format, va_list args) {
    vsnprintf(buffer, size, format, args);
    const size_t marker = sizeof(TRUNCATED_MARKER); /* includes the NUL */
    if (size >= marker) {
        memcpy(buffer + size - marker, TRUNCATED_MARKER, marker);
    }
}

void orchestrator_fmi2_logger(orchestrator_fmi2ComponentEnvironment env,
                              orchestrator_fmi2String instanceName,
                              orchestrator_fmi2Status status,
                              orchestrator_fmi2String category,
                              orchestrator_fmi2String message, ...) {
    char stack_buffer[ORCHESTRATOR_LOG_STACK_BUFFER];

    if (message == NULL) {
        orchestrator_log_message(env, instanceName, status, category, "(the FMU logged a NULL message)");
        return;
    }

    va_list args;
    va_list retry;
    va_start(args, message);
    va_copy(retry, args);

    const int needed = vsnprintf(stack_buffer, sizeof stack_buffer, message, args);
    va_end(args);

    if (needed < 0) {
        /* An encoding error in the format or its arguments: pass the format itself, marked. */
        va_end(retry);
        snprintf(stack_buffer, sizeof stack_buffer, "(unformattable log message; format: %s)", message);
        orchestrator_log_message(env, instanceName, status, category, stack_buffer);
        return;
    }

    if ((size_t)needed < sizeof stack_buffer) {
        va_end(retry);
        orchestrator_log_message(env, instanceName, status, category, stack_buffer);
        return;
    }

    const size_t size = (size_t)needed + 1;
    char *heap_buffer = malloc(size);
    if (heap_buffer == NULL) {
        format_or_mark_truncated(stack_buffer, sizeof stack_buffer, message, retry);
        va_end(retry);
        orchestrator_log_message(env, instanceName, status, category, stack_buffer);
        return;
    }
    vsnprintf(heap_buffer, size, message, retry);
    va_end(retry);
    orchestrator_log_message(env, instanceName, status, category, heap_buffer);
    free(heap_buffer);
}

void *orchestrator_fmi2_allocate_memory(size_t nobj, size_t size) {
    return calloc(nobj, size);
}

void orchestrator_fmi2_free_memory(void *obj) {
    free(obj);
}
