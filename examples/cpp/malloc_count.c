/* The malloc-counting shim of malloc_count.h.
 *
 * On glibc the program defines malloc, calloc, realloc, free and the aligned
 * allocators itself; the dynamic linker then binds every caller in the
 * process to them (the executable comes first in symbol lookup, and it
 * exports them: CMake's ENABLE_EXPORTS), libstiffness included, and a static
 * link binds the library's calls at link time. Each forwards to glibc's own
 * implementation (__libc_malloc, ...) after counting. Elsewhere the shim is
 * absent and malloc_count_available() says so. Compiled with -fno-builtin
 * so that the compiler does not treat these definitions as the built-ins. */
#include "malloc_count.h"

#include <errno.h> /* on glibc, also defines __GLIBC__ */
#include <stddef.h>

#if defined(__GLIBC__)

void *__libc_malloc(size_t size);
void *__libc_calloc(size_t count, size_t size);
void *__libc_realloc(void *ptr, size_t size);
void *__libc_memalign(size_t alignment, size_t size);
void __libc_free(void *ptr);

static volatile int counting;
static unsigned long allocations;
static unsigned long releases;

static void count_allocation(void) {
    if (counting) {
        __atomic_fetch_add(&allocations, 1UL, __ATOMIC_RELAXED);
    }
}

void *malloc(size_t size) {
    count_allocation();
    return __libc_malloc(size);
}

void *calloc(size_t count, size_t size) {
    count_allocation();
    return __libc_calloc(count, size);
}

void *realloc(void *ptr, size_t size) {
    count_allocation();
    return __libc_realloc(ptr, size);
}

void *memalign(size_t alignment, size_t size) {
    count_allocation();
    return __libc_memalign(alignment, size);
}

void *aligned_alloc(size_t alignment, size_t size) {
    count_allocation();
    return __libc_memalign(alignment, size);
}

int posix_memalign(void **out, size_t alignment, size_t size) {
    void *p;
    count_allocation();
    if (alignment < sizeof(void *) || (alignment & (alignment - 1)) != 0) {
        return EINVAL;
    }
    p = __libc_memalign(alignment, size);
    if (p == NULL) {
        return ENOMEM;
    }
    *out = p;
    return 0;
}

void free(void *ptr) {
    if (ptr != NULL && counting) {
        __atomic_fetch_add(&releases, 1UL, __ATOMIC_RELAXED);
    }
    __libc_free(ptr);
}

int malloc_count_available(void) { return 1; }

void malloc_count_start(void) {
    __atomic_store_n(&allocations, 0UL, __ATOMIC_SEQ_CST);
    __atomic_store_n(&releases, 0UL, __ATOMIC_SEQ_CST);
    counting = 1;
    __atomic_thread_fence(__ATOMIC_SEQ_CST);
}

void malloc_count_stop(unsigned long *out_allocations, unsigned long *out_releases) {
    __atomic_thread_fence(__ATOMIC_SEQ_CST);
    counting = 0;
    *out_allocations = __atomic_load_n(&allocations, __ATOMIC_SEQ_CST);
    *out_releases = __atomic_load_n(&releases, __ATOMIC_SEQ_CST);
}

#else

int malloc_count_available(void) { return 0; }
void malloc_count_start(void) {}
void malloc_count_stop(unsigned long *out_allocations, unsigned long *out_releases) {
    *out_allocations = 0;
    *out_releases = 0;
}

#endif
