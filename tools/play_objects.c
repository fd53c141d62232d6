/* wss-play's objects: decoding every level of a stream into drawable meshes,
 * and the stream cache for mesh sources (encoded once with the encoder's
 * defaults, then read back like any stream). */
#define _POSIX_C_SOURCE 200809L
#include "play_objects.h"

#include <errno.h>
#include <md5.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "common.h"

#ifndef WSS_VERSION
#define WSS_VERSION "unknown"
#endif

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int read_all(const char *path, uint8_t **data, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return WSS_ERR_IO;
    size_t cap = 1 << 16, n = 0, got;
    uint8_t *b = malloc(cap);
    if (!b) {
        fclose(f);
        return WSS_ERR_NOMEM;
    }
    while ((got = fread(b + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            uint8_t *t = realloc(b, cap * 2);
            if (!t) {
                free(b);
                fclose(f);
                return WSS_ERR_NOMEM;
            }
            b = t, cap *= 2;
        }
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(b);
        return WSS_ERR_IO;
    }
    *data = b, *len = n;
    return 0;
}

static int write_all(const char *path, const uint8_t *data, size_t len)
{
    char tmp[4200];
    int n = snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    if (n < 0 || (size_t)n >= sizeof tmp)
        return WSS_ERR_LIMIT;
    FILE *f = fopen(tmp, "wb");
    if (!f)
        return WSS_ERR_IO;
    int ok = fwrite(data, 1, len, f) == len;
    ok &= fclose(f) == 0;
    if (!ok || rename(tmp, path) != 0) {
        remove(tmp);
        return WSS_ERR_IO;
    }
    return 0;
}

static void mkdirs(const char *path)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *s = buf + 1; *s; s++)
        if (*s == '/') {
            *s = '\0';
            mkdir(buf, 0755);
            *s = '/';
        }
    mkdir(buf, 0755);
}

/* The cache file of a mesh encoded with settings es. */
static int cache_path(const WssMesh *m, const WssEncodeSettings *es, char *out, size_t len)
{
    MD5_CTX ctx;
    MD5Init(&ctx);
    char head[256];
    int n = snprintf(head, sizeof head, "wss-%s stream-v0 levels %d base %d bits %d quant %.17g "
                                        "even %d nv %d nf %d",
                     WSS_VERSION, es->levels, (int)es->base_faces, es->bits, es->quant,
                     es->even_details, (int)m->nv, (int)m->nf);
    MD5Update(&ctx, (const uint8_t *)head, (size_t)n);
    MD5Update(&ctx, (const uint8_t *)m->pos, (size_t)m->nv * 3 * sizeof *m->pos);
    MD5Update(&ctx, (const uint8_t *)m->tri, (size_t)m->nf * 3 * sizeof *m->tri);
    uint8_t d[16];
    MD5Final(d, &ctx);
    char hex[33];
    for (int i = 0; i < 16; i++)
        snprintf(hex + 2 * i, 3, "%02x", d[i]);
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    char dir[4096];
    if (xdg && *xdg)
        snprintf(dir, sizeof dir, "%s/wss/streams", xdg);
    else
        snprintf(dir, sizeof dir, "%s/.cache/wss/streams", home && *home ? home : "/tmp");
    mkdirs(dir);
    n = snprintf(out, len, "%s/%s.wss", dir, hex);
    return n < 0 || (size_t)n >= len ? WSS_ERR_LIMIT : 0;
}

static int level_from(const WssMesh *w, WssRenderProfile profile, PlayLevel *s)
{
    memset(s, 0, sizeof *s);
    size_t nv = (size_t)w->nv, nf = (size_t)w->nf;
    s->pos = malloc(nv * 3 * sizeof *s->pos);
    s->nrm = malloc(nv * 3 * sizeof *s->nrm);
    s->uv = malloc(nv * 2 * sizeof *s->uv);
    s->tri = malloc(nf * 3 * sizeof *s->tri);
    if (!s->pos || !s->nrm || !s->uv || !s->tri)
        return WSS_ERR_NOMEM;
    for (size_t i = 0; i < nv * 3; i++)
        s->pos[i] = (float)w->pos[i];
    memcpy(s->tri, w->tri, nf * 3 * sizeof *s->tri);
    wss_render_vertex_normals(w->nv, s->pos, w->nf, s->tri, s->nrm);
    wss_render_planar_uv(w->nv, s->pos, s->uv);
    if (profile == WSS_PROFILE_MOBILE) {
        s->xpos = malloc(nv * 3 * sizeof *s->xpos);
        if (!s->xpos)
            return WSS_ERR_NOMEM;
        int rc = wss_render_to_fixed(w->nv, s->pos, s->xpos);
        if (rc)
            return rc;
    }
    for (int k = 0; k < 3; k++)
        s->bounds[k] = s->bounds[k + 3] = nv ? s->pos[k] : 0.0f;
    for (size_t i = 1; i < nv; i++)
        for (int k = 0; k < 3; k++) {
            float v = s->pos[3 * i + k];
            s->bounds[k] = v < s->bounds[k] ? v : s->bounds[k];
            s->bounds[k + 3] = v > s->bounds[k + 3] ? v : s->bounds[k + 3];
        }
    s->m = (WssRenderMesh){ .nv = w->nv, .nf = w->nf, .pos = s->pos, .xpos = s->xpos,
                            .normal = s->nrm, .uv = s->uv, .tri = s->tri,
                            .bounds = s->bounds };
    return 0;
}

/* The coded mesh of o: its stream, or its mesh encoded (or found in the cache). */
static int coded_of(const WssSceneObject *o, FILE *log, WssCoded *c, int *cached, char *err,
                    size_t errlen)
{
    size_t sl = strlen(o->source);
    uint8_t *bytes = NULL;
    size_t len = 0;
    int rc, truncated = 0;
    *cached = 0;
    if (sl > 4 && !strcmp(o->source + sl - 4, ".wss")) {
        if ((rc = read_all(o->source, &bytes, &len)) != 0) {
            snprintf(err, errlen, "%.900s: cannot read: %s", o->source, wss_strerror(rc));
            return rc;
        }
        rc = wss_stream_read(bytes, len, c, &truncated, err, errlen);
        free(bytes);
        return rc;
    }
    if (!strncmp(o->source, "mesh:", 5)) {
        snprintf(err, errlen, "%.900s: the test-mesh folder is missing ($WSS_MESH_DIR or "
                              "~/.cache/wss/meshes; tools/fetch-meshes.sh fills it)", o->source);
        return WSS_ERR_IO;
    }
    WssMesh m = { 0 };
    if ((rc = wss_tool_load_mesh(o->source, &m, err, errlen)) != 0)
        return rc;
    WssEncodeSettings es;
    wss_encode_default_settings(&es);
    es.levels = o->levels < 1 ? 1 : o->levels;
    es.base_faces = o->base_faces;
    char path[4200];
    if ((rc = cache_path(&m, &es, path, sizeof path)) != 0) {
        wss_mesh_free(&m);
        snprintf(err, errlen, "%.900s: cache path too long", o->source);
        return rc;
    }
    if (read_all(path, &bytes, &len) == 0) {
        rc = wss_stream_read(bytes, len, c, &truncated, NULL, 0);
        free(bytes);
        if (rc == 0 && !truncated && c->levels == es.levels) {
            wss_mesh_free(&m);
            *cached = 1;
            return 0;
        }
        wss_coded_free(c); /* damaged or stale: encode again */
    }
    if (log)
        fprintf(log, "wss-play: encoding %s (%s, %d faces, %d levels) into the stream cache...",
                o->name, o->source, (int)m.nf, es.levels);
    if (log)
        fflush(log);
    double t0 = now_s();
    rc = wss_encode(&m, &es, c, NULL, err, errlen);
    wss_mesh_free(&m);
    if (rc) {
        if (log)
            fprintf(log, " failed\n");
        return rc;
    }
    if (log)
        fprintf(log, " %.1f s\n", now_s() - t0);
    if (wss_stream_write(c, &bytes, &len, NULL, 0) == 0) {
        if (write_all(path, bytes, len) != 0 && log)
            fprintf(log, "wss-play: note: cannot write the cache file %s\n", path);
        free(bytes);
    }
    return 0;
}

int play_object_load(const WssSceneObject *o, WssRenderProfile profile, int keep_sr, FILE *log,
                     PlayObject *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    WssCoded c = { 0 };
    char e2[1024] = "";
    int rc = coded_of(o, log, &c, &out->cached, e2, sizeof e2);
    if (rc) {
        snprintf(err, errlen, "object %s: %s", o->name, e2[0] ? e2 : wss_strerror(rc));
        return rc;
    }
    WssSemiRegular *sr = NULL;
    int levels = c.levels;
    rc = wss_reconstruct(&c, levels, 1, &sr, e2, sizeof e2);
    if (rc) {
        wss_coded_free(&c);
        snprintf(err, errlen, "object %s: %s: %s", o->name, o->source, e2);
        return rc;
    }
    for (int j = 0; j <= levels && !rc; j++) {
        WssMesh m = { 0 };
        rc = wss_sr_to_mesh(sr, &c.lattice, j, 0, &m);
        if (!rc)
            rc = level_from(&m, profile, &out->lv[j]);
        wss_mesh_free(&m);
        out->levels = j;
    }
    if (keep_sr && !rc)
        out->sr = sr, out->lat = c.lattice;
    else
        wss_sr_free(sr);
    wss_coded_free(&c);
    if (rc) {
        snprintf(err, errlen, "object %s: %s: %s%s", o->name, o->source, wss_strerror(rc),
                 rc == WSS_ERR_LIMIT ? " (beyond the mobile profile's fixed-point range)" : "");
        play_object_free(out);
        return rc;
    }
    if (o->textured) {
        int lim = profile == WSS_PROFILE_MOBILE ? WSS_RENDER_MAX_TEXTURE_MOBILE
                                                : WSS_RENDER_MAX_TEXTURE;
        if (o->texture[0]) {
            rc = wss_texture_load_png(&out->tex, o->texture);
            if (!rc && (out->tex.width > lim || out->tex.height > lim))
                rc = WSS_ERR_LIMIT;
        } else {
            int size = o->checker_size > lim ? lim : o->checker_size;
            rc = wss_texture_checker(&out->tex, size, o->checker_cell, 0xffffffffu,
                                     0xff3060c0u);
        }
        if (rc) {
            snprintf(err, errlen, "object %s: texture %s: %s", o->name,
                     o->texture[0] ? o->texture : "checker", wss_render_strerror(rc));
            play_object_free(out);
            return rc;
        }
    }
    return 0;
}

void play_object_free(PlayObject *p)
{
    for (int j = 0; j <= WSS_MAX_LEVELS; j++) {
        PlayLevel *s = &p->lv[j];
        free(s->pos), free(s->nrm), free(s->uv), free(s->xpos), free(s->tri);
    }
    wss_texture_free(&p->tex);
    wss_sr_free(p->sr);
    memset(p, 0, sizeof *p);
}
