/* Device profiles: the constants of Equation 1 (Tack et al. 2004, section
 * 4.3) as versioned plain text, one "key value..." line each, with the host,
 * build and date they were measured on, and the per-host, per-build cache. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "wss_control.h"

#ifndef WSS_BUILD_ID
#define WSS_BUILD_ID "unknown-build"
#endif

#define MAGIC "wss-device-profile"

static void say(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void say(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || !errlen)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

const char *wss_profile_build_id(void) { return WSS_BUILD_ID; }

void wss_profile_host(char *buf, size_t len)
{
    if (gethostname(buf, len) != 0 || !buf[0])
        snprintf(buf, len, "unknown-host");
    buf[len - 1] = '\0';
    for (char *c = buf; *c; c++)
        if (*c == ' ' || *c == '/' || *c == '\t')
            *c = '_';
}

static void put_const(FILE *f, const char *name, const WssConstant *c)
{
    fprintf(f, "%s %.9g %.4g %.6f %.5f %.5f %d %d\n", name, c->value, c->se, c->r2,
            c->resid_rms, c->resid_max, c->n, c->used);
}

int wss_profile_write(const char *path, const WssDeviceProfile *p, char *err, size_t errlen)
{
    char tmp[4200];
    if (snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid()) >= (int)sizeof tmp) {
        say(err, errlen, "%s: path too long", path);
        return WSS_ERR_LIMIT;
    }
    FILE *f = fopen(tmp, "w");
    if (!f) {
        say(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return WSS_ERR_IO;
    }
    fprintf(f, MAGIC " %d\n", WSS_DEVICE_PROFILE_VERSION);
    fprintf(f, "# Equation 1 constants (ms per unit); columns: value, standard error, R^2,\n"
               "# relative residual rms and max, configurations fitted and kept\n");
    fprintf(f, "profile %s\n", p->profile == WSS_PROFILE_MOBILE ? "mobile" : "desktop");
    fprintf(f, "size %d %d\n", p->width, p->height);
    fprintf(f, "host %s\n", p->host);
    fprintf(f, "build %s\n", p->build);
    fprintf(f, "date %s\n", p->date);
    fprintf(f, "runs %d\n", p->runs);
    fprintf(f, "frames %lld\n", (long long)p->frames);
    fprintf(f, "seconds %.3f\n", p->seconds);
    fprintf(f, "pshaded %.6f\n", p->pshaded);
    fprintf(f, "scale %.6f\n", p->scale);
    fprintf(f, "reference %.6f\n", p->reference > 0 ? p->reference : 1.0);
    put_const(f, "tfixed", &p->tfixed);
    put_const(f, "tmp", &p->tmp);
    put_const(f, "tvl", &p->tvl);
    put_const(f, "tl", &p->tl);
    put_const(f, "tvl1", &p->tvl1);
    for (int m = 0; m < WSS_MODE_COUNT; m++) {
        if (!p->have_mode[m])
            continue;
        char name[64];
        snprintf(name, sizeof name, "trf.%s", wss_model_mode_name(m));
        put_const(f, name, &p->trf[m]);
        snprintf(name, sizeof name, "trs.%s", wss_model_mode_name(m));
        put_const(f, name, &p->trs[m]);
        snprintf(name, sizeof name, "trp.%s", wss_model_mode_name(m));
        put_const(f, name, &p->trp[m]);
        snprintf(name, sizeof name, "trd.%s", wss_model_mode_name(m));
        put_const(f, name, &p->trd[m]);
        snprintf(name, sizeof name, "trn.%s", wss_model_mode_name(m));
        put_const(f, name, &p->trn[m]);
    }
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        say(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        remove(tmp);
        return WSS_ERR_IO;
    }
    return 0;
}

static int get_const(const char *rest, WssConstant *c)
{
    return sscanf(rest, "%lf %lf %lf %lf %lf %d %d", &c->value, &c->se, &c->r2, &c->resid_rms,
                  &c->resid_max, &c->n, &c->used) == 7 ? 0 : -1;
}

/* Copies the rest of a line (without its newline) into dst. */
static void get_word(const char *rest, char *dst, size_t len)
{
    snprintf(dst, len, "%s", rest);
    dst[strcspn(dst, "\r\n")] = '\0';
}

int wss_profile_read(const char *path, WssDeviceProfile *p, char *err, size_t errlen)
{
    memset(p, 0, sizeof *p);
    FILE *f = fopen(path, "r");
    if (!f) {
        say(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return WSS_ERR_IO;
    }
    char line[512];
    int version = -1, lineno = 1, seen = 0, rc = 0;
    if (!fgets(line, sizeof line, f) || sscanf(line, MAGIC " %d", &version) != 1) {
        fclose(f);
        say(err, errlen, "%s: not a device profile (no '" MAGIC "' line)", path);
        return WSS_ERR_PARSE;
    }
    if (version != WSS_DEVICE_PROFILE_VERSION) {
        fclose(f);
        say(err, errlen, "%s: device profile version %d, this build reads %d", path, version,
            WSS_DEVICE_PROFILE_VERSION);
        return WSS_ERR_UNSUPPORTED;
    }
    p->version = version;
    p->scale = 1.0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (line[0] == '#' || line[0] == '\n')
            continue;
        char key[64];
        int off = 0;
        if (sscanf(line, "%63s %n", key, &off) != 1)
            continue;
        const char *rest = line + off;
        int bad = 0;
        if (!strcmp(key, "profile")) {
            if (!strncmp(rest, "mobile", 6))
                p->profile = WSS_PROFILE_MOBILE;
            else if (!strncmp(rest, "desktop", 7))
                p->profile = WSS_PROFILE_DESKTOP;
            else
                bad = 1;
        } else if (!strcmp(key, "size")) {
            bad = sscanf(rest, "%d %d", &p->width, &p->height) != 2 || p->width < 1 ||
                  p->height < 1;
        } else if (!strcmp(key, "host")) {
            get_word(rest, p->host, sizeof p->host);
        } else if (!strcmp(key, "build")) {
            get_word(rest, p->build, sizeof p->build);
        } else if (!strcmp(key, "date")) {
            get_word(rest, p->date, sizeof p->date);
        } else if (!strcmp(key, "runs")) {
            bad = sscanf(rest, "%d", &p->runs) != 1;
        } else if (!strcmp(key, "frames")) {
            long long v;
            bad = sscanf(rest, "%lld", &v) != 1;
            p->frames = v;
        } else if (!strcmp(key, "seconds")) {
            bad = sscanf(rest, "%lf", &p->seconds) != 1;
        } else if (!strcmp(key, "pshaded")) {
            bad = sscanf(rest, "%lf", &p->pshaded) != 1;
        } else if (!strcmp(key, "scale")) {
            bad = sscanf(rest, "%lf", &p->scale) != 1 || !(p->scale > 0);
        } else if (!strcmp(key, "reference")) {
            bad = sscanf(rest, "%lf", &p->reference) != 1 || !(p->reference > 0), seen |= 16;
        } else if (!strcmp(key, "tfixed")) {
            bad = get_const(rest, &p->tfixed), seen |= 1;
        } else if (!strcmp(key, "tmp")) {
            bad = get_const(rest, &p->tmp), seen |= 2;
        } else if (!strcmp(key, "tvl")) {
            bad = get_const(rest, &p->tvl), seen |= 4;
        } else if (!strcmp(key, "tl")) {
            bad = get_const(rest, &p->tl), seen |= 8;
        } else if (!strcmp(key, "tvl1")) {
            bad = get_const(rest, &p->tvl1);
        } else if (strlen(key) > 4 && key[0] == 't' && key[1] == 'r' && key[3] == '.' &&
                   strchr("fspdn", key[2])) {
            int m = 0;
            while (m < WSS_MODE_COUNT && strcmp(key + 4, wss_model_mode_name(m)))
                m++;
            if (m == WSS_MODE_COUNT) {
                bad = 1;
            } else {
                /* trf, trs, trp are required; trd and trn are 0 when absent */
                WssConstant *c = key[2] == 'f' ? &p->trf[m] : key[2] == 's' ? &p->trs[m]
                               : key[2] == 'p' ? &p->trp[m] : key[2] == 'd' ? &p->trd[m]
                                                                            : &p->trn[m];
                bad = get_const(rest, c);
                p->have_mode[m] |= key[2] == 'f' ? 1 : key[2] == 's' ? 2 : key[2] == 'p' ? 4 : 0;
            }
        } else {
            bad = 1;
        }
        if (bad) {
            say(err, errlen, "%s:%d: bad line '%.*s'", path, lineno,
                (int)strcspn(line, "\r\n"), line);
            rc = WSS_ERR_PARSE;
            break;
        }
    }
    fclose(f);
    if (!rc && (seen != 31 || !p->width)) {
        say(err, errlen,
            "%s: incomplete device profile (size, reference, tfixed, tmp, tvl, tl needed)", path);
        rc = WSS_ERR_PARSE;
    }
    int modes = 0;
    for (int m = 0; !rc && m < WSS_MODE_COUNT; m++) {
        if (p->have_mode[m] && p->have_mode[m] != 7) {
            say(err, errlen, "%s: mode %s lacks one of trf, trs, trp", path,
                wss_model_mode_name(m));
            rc = WSS_ERR_PARSE;
        }
        p->have_mode[m] = p->have_mode[m] == 7;
        modes += p->have_mode[m];
    }
    if (!rc && !modes) {
        say(err, errlen, "%s: no rendering mode calibrated", path);
        rc = WSS_ERR_PARSE;
    }
    if (rc)
        memset(p, 0, sizeof *p);
    return rc;
}

/* FNV-1a, to keep the build identifier out of the file name. */
static uint32_t fnv1a(const char *s)
{
    uint32_t h = 2166136261u;
    for (; *s; s++)
        h = (h ^ (uint8_t)*s) * 16777619u;
    return h;
}

static int cache_dir(char *buf, size_t len)
{
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    int n = xdg && *xdg ? snprintf(buf, len, "%s/wss", xdg)
                        : snprintf(buf, len, "%s/.cache/wss", home && *home ? home : "/tmp");
    return n < 0 || (size_t)n >= len ? WSS_ERR_LIMIT : 0;
}

int wss_profile_cache_path(WssRenderProfile profile, int width, int height, char *buf,
                           size_t len)
{
    char dir[4096], host[64];
    if (cache_dir(dir, sizeof dir))
        return WSS_ERR_LIMIT;
    wss_profile_host(host, sizeof host);
    /* the format's version is in the name: builds that read another version
     * keep their own caches instead of recalibrating over each other's */
    int n = snprintf(buf, len, "%s/device%d-%s-%08x-%s-%dx%d.profile", dir,
                     WSS_DEVICE_PROFILE_VERSION, host, fnv1a(wss_profile_build_id()),
                     profile == WSS_PROFILE_MOBILE ? "mobile" : "desktop", width, height);
    return n < 0 || (size_t)n >= len ? WSS_ERR_LIMIT : 0;
}

static void make_dirs(const char *path)
{
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s", path);
    for (char *c = tmp + 1; *c; c++)
        if (*c == '/') {
            *c = '\0';
            mkdir(tmp, 0755);
            *c = '/';
        }
}

int wss_profile_obtain(const char *device, WssRenderProfile profile, int width, int height,
                       FILE *log, WssDeviceProfile *out, char *err, size_t errlen)
{
    if (device)
        return wss_profile_read(device, out, err, errlen);
    char path[4200];
    int rc = wss_profile_cache_path(profile, width, height, path, sizeof path);
    if (rc) {
        say(err, errlen, "the profile cache path is too long");
        return rc;
    }
    if (access(path, R_OK) == 0 && wss_profile_read(path, out, NULL, 0) == 0 &&
        out->profile == profile && out->width == width && out->height == height &&
        !strcmp(out->build, wss_profile_build_id()))
        return 0;
    if (log)
        fprintf(log, "no device profile for this host and build: calibrating (%s)\n", path);
    WssCalibrateSettings cs;
    wss_calibrate_default_settings(&cs);
    cs.profile = profile;
    cs.width = width;
    cs.height = height;
    cs.log = log;
    rc = wss_calibrate(&cs, out, err, errlen);
    if (rc)
        return rc;
    make_dirs(path);
    if (wss_profile_write(path, out, err, errlen) != 0 && log)
        fprintf(log, "the profile could not be cached: %s\n", err ? err : "");
    return 0;
}
