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

void *wss_alloc_pages(size_t bytes, size_t *mapped)
{
    *mapped = 0;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    /* Huge pages on the block's whole 2 MiB chunks, and on a last partial
     * chunk when it is at least half used: the block is written mostly from
     * its start, so a huge page costs at most twice the memory of the pages
     * written, for a fortieth of the time (a 4 KiB page touched first costs
     * 12-15 us on a paravirtualised VM, a huge page ~0.3 us per 4 KiB). */
    const size_t page = 4096, full = bytes & ~(HUGE_PAGE - 1);
    const size_t huge = full + (bytes - full >= HUGE_PAGE / 2 ? HUGE_PAGE : 0);
    const size_t len = huge >= bytes ? huge : (bytes + page - 1) & ~(page - 1);
    if (!bytes)
        return NULL;
    uint8_t *m = mmap(NULL, len + HUGE_PAGE, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS,
                      -1, 0);
    if (m == MAP_FAILED)
        return NULL;
    /* Aligned to 2 MiB inside the mapping; the rest given back. */
    const uintptr_t a = ((uintptr_t)m + HUGE_PAGE - 1) & ~(uintptr_t)(HUGE_PAGE - 1);
    if (a > (uintptr_t)m)
        munmap(m, a - (uintptr_t)m);
    const uintptr_t end = (uintptr_t)m + len + HUGE_PAGE;
    if (end > a + len)
        munmap((void *)(a + len), end - (a + len));
    if (huge)
        (void)madvise((void *)a, huge, MADV_HUGEPAGE);
    *mapped = len;
    return (void *)a;
#else
    return calloc(bytes ? bytes : 1, 1);
#endif
}

void wss_free_pages(void *p, size_t mapped)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (p && mapped)
        munmap(p, mapped);
#else
    (void)mapped;
    free(p);
#endif
}

void *wss_buffer_alloc(size_t bytes)
{
    return wss_alloc_large(bytes);
}
