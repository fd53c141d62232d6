/* Allocation of the large per-level arrays. A fresh level of a few MiB
 * costs more in first-touch page faults than in arithmetic, so big arrays
 * ask for transparent huge pages where Linux offers them. */
#define _DEFAULT_SOURCE
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#ifdef __linux__
#include <sys/mman.h>
#endif

#include "sr_internal.h"

#define HUGE_PAGE ((size_t)2 << 20)

/* Blocks kept between decodes. A decode allocates its per-level arrays and
 * frees them when the caller is done; glibc returns the larger ones to the
 * system (munmap above its mmap threshold, trimming of the heap's top), so
 * every decode pays first-touch page faults afresh, and on this project's
 * paravirtualised machine a 4 KiB fault costs ~12 us of CPU time: a 70 dB
 * prefix of bunny00 decoded to level 3 faulted 338 pages (1.35 MiB), ~5 ms
 * of a 9.5 ms decode (RESULTS.md, "Decoding at 70 dB: ..."). The arrays of
 * wss_alloc_large are therefore recorded while live, and wss_free_large keeps
 * up to KEEP_BLOCKS of them (at most KEEP_BYTES together; when the slots are
 * full, a larger block takes the place of the smallest) for the next request
 * of a size they can hold (best fit, at most twice the size asked), as video
 * decoders keep a pool of frame buffers. A pointer wss_free_large
 * does not know goes to free(). The lock is a spin flag: the critical
 * sections are a few dozen loads. */
#define KEEP_MIN    ((size_t)64 << 10)
#define KEEP_BLOCKS 32
#define KEEP_BYTES  ((size_t)96 << 20)
#define LIVE_MAX    128

typedef struct {
    void *p;
    size_t size;
} Block;

static Block live[LIVE_MAX];   /* wss_alloc_large's blocks not yet freed */
static Block kept[KEEP_BLOCKS]; /* freed blocks kept for reuse */
static size_t kept_bytes;
static atomic_flag pool_lock = ATOMIC_FLAG_INIT;

static void pool_enter(void)
{
    while (atomic_flag_test_and_set_explicit(&pool_lock, memory_order_acquire))
        ;
}

static void pool_leave(void)
{
    atomic_flag_clear_explicit(&pool_lock, memory_order_release);
}

/* Records p (size bytes) as live; a full table leaves it unrecorded, and
 * wss_free_large then hands it to free() like any other pointer. */
static void live_add(void *p, size_t size)
{
    for (int i = 0; i < LIVE_MAX; i++)
        if (!live[i].p) {
            live[i].p = p, live[i].size = size;
            return;
        }
}

/* The same rule as wss_alloc_pages for the region decodes' block: huge pages
 * on the whole 2 MiB chunks and on a last chunk at least half used, so that a
 * full decode and a region decode pay for their first touches alike. */
static void *alloc_new(size_t bytes, size_t *size)
{
    if (bytes < HUGE_PAGE / 2) {
        *size = bytes ? bytes : 1;
        return malloc(*size);
    }
    *size = (bytes + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
    void *p = aligned_alloc(HUGE_PAGE, *size);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const size_t full = bytes & ~(HUGE_PAGE - 1);
    const size_t huge = full + (bytes - full >= HUGE_PAGE / 2 ? HUGE_PAGE : 0);
    if (p && huge)
        madvise(p, huge, MADV_HUGEPAGE);
#endif
    return p;
}

void *wss_alloc_large(size_t bytes)
{
    if (bytes < KEEP_MIN)
        return malloc(bytes ? bytes : 1);
    pool_enter();
    int best = -1;
    for (int i = 0; i < KEEP_BLOCKS; i++)
        if (kept[i].p && kept[i].size >= bytes && kept[i].size / 2 <= bytes &&
            (best < 0 || kept[i].size < kept[best].size))
            best = i;
    void *p = NULL;
    size_t size = 0;
    if (best >= 0) {
        p = kept[best].p, size = kept[best].size;
        kept_bytes -= size;
        kept[best].p = NULL;
    }
    pool_leave();
    if (!p && !(p = alloc_new(bytes, &size)))
        return NULL;
    pool_enter();
    live_add(p, size);
    pool_leave();
    return p;
}

void wss_free_large(void *p)
{
    if (!p)
        return;
    pool_enter();
    int i = 0;
    while (i < LIVE_MAX && live[i].p != p)
        i++;
    if (i == LIVE_MAX) {
        pool_leave();
        free(p);
        return;
    }
    const size_t size = live[i].size;
    live[i].p = NULL;
    int slot = -1;
    for (int k = 0; k < KEEP_BLOCKS && slot < 0; k++)
        if (!kept[k].p)
            slot = k;
    void *evicted = NULL;
    if (slot < 0) {
        slot = 0;
        for (int k = 1; k < KEEP_BLOCKS; k++)
            if (kept[k].size < kept[slot].size)
                slot = k;
        if (kept[slot].size < size) {
            evicted = kept[slot].p;
            kept_bytes -= kept[slot].size;
            kept[slot].p = NULL;
        } else {
            slot = -1;
        }
    }
    const int keep = slot >= 0 && kept_bytes + size <= KEEP_BYTES;
    if (keep)
        kept[slot].p = p, kept[slot].size = size, kept_bytes += size;
    pool_leave();
    free(evicted);
    if (!keep)
        free(p);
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

WssPageBlock *wss_page_block_new(size_t bytes)
{
    WssPageBlock *b = malloc(sizeof *b);
    if (!b)
        return NULL;
    if (!(b->p = wss_alloc_pages(bytes, &b->mapped))) {
        free(b);
        return NULL;
    }
    b->bytes = bytes;
    atomic_init(&b->refs, 1);
    return b;
}

void wss_page_block_retain(WssPageBlock *b)
{
    atomic_fetch_add_explicit(&b->refs, 1, memory_order_relaxed);
}

void wss_page_block_release(WssPageBlock *b)
{
    if (!b || atomic_fetch_sub_explicit(&b->refs, 1, memory_order_acq_rel) != 1)
        return;
    wss_free_pages(b->p, b->mapped);
    free(b);
}

int wss_page_block_holds(const WssPageBlock *b, const void *p)
{
    /* Compared as integers: p may point into another allocation. */
    const uintptr_t a = (uintptr_t)p, lo = (uintptr_t)(b ? b->p : NULL);
    return b && p && a >= lo && a < lo + b->bytes;
}

void *wss_buffer_alloc(size_t bytes)
{
    /* Freed by the caller with free(): never one of the pool's blocks. */
    size_t size;
    return alloc_new(bytes, &size);
}
