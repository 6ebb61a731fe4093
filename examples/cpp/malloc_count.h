/* A malloc-counting shim: every heap allocation and release of the process
 * (C, C++ and the Rust library alike) goes through malloc_count.c while
 * counting is on. */
#ifndef MALLOC_COUNT_H
#define MALLOC_COUNT_H

#ifdef __cplusplus
extern "C" {
#endif

/* Whether the shim replaces the C library's allocator on this platform. */
int malloc_count_available(void);
/* Zeroes the counters and starts counting. */
void malloc_count_start(void);
/* Stops counting; writes the allocations (malloc, calloc, realloc, the
 * aligned ones) and the releases (free) seen since the start. */
void malloc_count_stop(unsigned long *allocations, unsigned long *releases);

#ifdef __cplusplus
}
#endif

#endif
