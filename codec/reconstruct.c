/* The decoder's synthesis: base mesh, then per level Loop prediction plus
 * the level's details in the local frame of the prediction
 * (conformance/SPEC.md, "Decoding process"). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "frame.h"
#include "sr_internal.h"

void wss_coded_free(WssCoded *c)
{
    if (!c)
        return;
    free(c->base_q);
    free(c->base_tri);
    const WssPageBlock *block = c->cache ? c->cache->block : NULL;
    for (int j = 0; j <= WSS_MAX_LEVELS; j++)
        if (!wss_page_block_holds(block, c->coeff[j]))
            wss_free_large(c->coeff[j]);
    free(c->face_region);
    free(c->region_decoded);
    free(c->region_levels);
    free(c->border_levels);
    free(c->face_levels);
    free(c->face_detail_levels);
    if (c->cache) {
        wss_sr_free(c->cache->sr);
        wss_page_block_release(c->cache->block);
        free(c->cache);
    }
    memset(c, 0, sizeof *c);
}

int64_t wss_restricted_details_bound(const WssSemiRegular *sr, const WssCoded *c, int level)
{
    const uint8_t *fl = c->face_detail_levels ? c->face_detail_levels : c->face_levels;
    int64_t most = 0;
    for (int j = 1; j <= level && fl; j++) {
        /* What wss_add_details_sparse holds: the base vertices and edge
         * points of the faces given details, and one face's inner points. */
        int64_t faces = 0, edges = 0;
        for (int32_t t = 0; t < c->nbf; t++)
            faces += fl[t] >= j;
        for (int32_t e = 0; e < sr->nbe; e++) {
            const int32_t f = sr->edge_face[2 * e], g = sr->edge_face[2 * e + 1];
            edges += (f >= 0 && fl[f] >= j) || (g >= 0 && fl[g] >= j);
        }
        const int64_t n = (int64_t)1 << j, corners = 3 * faces < sr->nbv ? 3 * faces : sr->nbv;
        const int64_t held = faces ? corners + edges * (n - 1) + (n - 1) * (n - 2) / 2 : 0;
        most = held > most ? held : most;
    }
    return most;
}

int wss_reconstruct(const WssCoded *c, int level, int details, WssSemiRegular **out, char *err,
                    size_t errlen)
{
    if (!c || !out || level < 0 || level > c->levels)
        return WSS_ERR_INVAL;
    *out = NULL;
    WssSemiRegular *sr = NULL;
    int rc = 0;
    /* The reader's mesh, when it was built to this level: the same topology
     * (wss_sr_create is a function of the base triangles and the level). */
    if (c->cache && c->cache->sr && c->cache->sr->levels == level) {
        sr = c->cache->sr;
        c->cache->sr = NULL;
    } else if ((rc = wss_sr_create(c->base_tri, c->nbf, c->nbv, level, &sr, err, errlen)) != 0) {
        return rc;
    }
    /* A restricted synthesis (a region decode, SPEC 10.7) works and keeps
     * pages only where the asked faces need it: positions allocated zeroed
     * and untouched elsewhere, frames held one vertex at a time. */
    const int restricted = c->face_levels != NULL;
    uint8_t *mask = NULL;
    if (restricted && (!(mask = malloc((size_t)c->nbf)) ||
                       (rc = wss_sr_alloc_positions_zeroed(sr)) != 0)) {
        rc = rc ? rc : WSS_ERR_NOMEM;
        free(mask);
        goto fail;
    }
    if ((rc = wss_sr_set_base(sr, c->base_q)) != 0) {
        free(mask);
        goto fail;
    }
    /* One scratch for the sparse details of every level, sized for the
     * finest one but touched only as far as a level's nonzero details reach,
     * so its pages are faulted once, not once per level: the one the reader
     * left after the positions (wss_sr_alloc_positions_block) when it holds
     * every level's details. */
    int32_t *scratch = NULL, *own_scratch = NULL;
    if (restricted && details && level > 0) {
        const int64_t most = wss_restricted_details_bound(sr, c, level);
        if (sr->topo->scratch && sr->topo->scratch_bytes >= 4 * (size_t)most * sizeof(int32_t))
            scratch = (int32_t *)(void *)sr->topo->scratch;
        else if (!(scratch = own_scratch = malloc(4 * (size_t)(most ? most : 1) * sizeof(int32_t)))) {
            free(mask);
            rc = WSS_ERR_NOMEM;
            goto fail;
        }
    }
    int32_t *frames = NULL;
    if (!restricted && details && level > 0 &&
        !(frames = wss_alloc_large(9 * (size_t)sr->nv[level] * sizeof(int32_t)))) {
        rc = WSS_ERR_NOMEM;
        goto fail;
    }
    for (int j = 0; j < level && !rc; j++) {
        if (restricted)
            for (int32_t t = 0; t < c->nbf; t++)
                mask[t] = c->face_levels[t] >= j + 1;
        rc = wss_loop_predict_where(sr, j, mask);
        if (!rc && details && c->coeff[j + 1]) {
            if (restricted) {
                if (c->face_detail_levels)
                    for (int32_t t = 0; t < c->nbf; t++)
                        mask[t] = c->face_detail_levels[t] >= j + 1;
                rc = wss_add_details_sparse(sr, j + 1, c->coeff[j + 1], c->quant_step, mask, scratch);
            } else {
                rc = wss_frames_where(sr, j + 1, frames, c->coeff[j + 1]);
                if (!rc)
                    wss_apply_details(sr, j + 1, frames, c->coeff[j + 1], c->quant_step);
            }
        }
    }
    wss_free_large(frames);
    free(own_scratch);
    free(mask);
    if (rc)
        goto fail;
    *out = sr;
    return 0;
fail:
    if (err && errlen && !err[0])
        snprintf(err, errlen, "%s", wss_strerror(rc));
    wss_sr_free(sr);
    return rc;
}
