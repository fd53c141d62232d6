/* Allocation of the large per-level arrays. A fresh level of a few MiB
 * costs more in first-touch page faults than in arithmetic, so big arrays
 * ask for transparent huge pages where Linux offers them. */
#define _DEFAULT_SOURCE
#include <stdint.h>
#include <stdlib.h>
#ifdef __linux__
#include <sys/mman.h>
#endif

#include "sr_internal.h"

#define HUGE_PAGE ((size_t)2 << 20)

void *wss_alloc_large(size_t bytes)
{
    if (bytes < HUGE_PAGE)
        return malloc(bytes ? bytes : 1);
    const size_t size = (bytes + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
    void *p = aligned_alloc(HUGE_PAGE, size);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (p)
        madvise(p, size, MADV_HUGEPAGE);
#endif
    return p;
}

void wss_prefault(void *p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    const uintptr_t page = 4096, a = (uintptr_t)p & ~(page - 1);
    const uintptr_t b = ((uintptr_t)p + bytes + page - 1) & ~(page - 1);
    if (bytes)
        (void)madvise((void *)a, b - a, MADV_POPULATE_WRITE); /* older kernels: EINVAL, no-op */
#else
    (void)p, (void)bytes;
#endif
}

void *wss_buffer_alloc(size_t bytes)
{
    return wss_alloc_large(bytes);
}
