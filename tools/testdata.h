/* Where the real test meshes are: the folder named by WSS_MESH_DIR, else the
 * user cache that tools/fetch-meshes.sh fills ($XDG_CACHE_HOME/wss/meshes, or
 * ~/.cache/wss/meshes). Header-only so that tests of every module can use it. */
#ifndef WSS_TESTDATA_H
#define WSS_TESTDATA_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Exit status by which a meson test reports that it was skipped. */
#define WSS_TEST_SKIP 77

/* Writes the folder into buf; returns 0 when it exists, -1 otherwise. */
static inline int wss_testdata_dir(char *buf, size_t len)
{
    const char *env = getenv("WSS_MESH_DIR");
    int n;
    if (env && *env) {
        n = snprintf(buf, len, "%s", env);
    } else {
        const char *xdg = getenv("XDG_CACHE_HOME");
        const char *home = getenv("HOME");
        if (xdg && *xdg)
            n = snprintf(buf, len, "%s/wss/meshes", xdg);
        else
            n = snprintf(buf, len, "%s/.cache/wss/meshes", home ? home : ".");
    }
    if (n < 0 || (size_t)n >= len)
        return -1;
    return access(buf, R_OK | X_OK) == 0 ? 0 : -1;
}

/* Full path of mesh `name` (e.g. "bunny00.off"); 0 when the file exists. */
static inline int wss_testdata_mesh(const char *name, char *buf, size_t len)
{
    char dir[4096];
    wss_testdata_dir(dir, sizeof dir);
    const int n = snprintf(buf, len, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= len)
        return -1;
    return access(buf, R_OK) == 0 ? 0 : -1;
}

/* Quick runs (WSS_TEST_QUICK set, as the sanitizer configuration of
 * tools/dev.sh sets it): tests that decimate or remesh whole real meshes
 * leave out the largest one, bunny00 (69.5k faces), whose code paths the
 * smaller meshes take as well. Measured in a sanitizer build (-O1), CPU time
 * of the decimate, remesh and encoder tests with and without it: 106, 83 and
 * 85 s against 61, 21 and 30 s. Returns 1, saying so on stdout, when `name` is to be
 * left out. The other configurations run every mesh. */
static inline int wss_testdata_left_out(const char *name)
{
    const char *q = getenv("WSS_TEST_QUICK");
    if (!q || !*q || !strcmp(q, "0") || strcmp(name, "bunny00.off"))
        return 0;
    printf("WSS_TEST_QUICK: %s left out\n", name);
    return 1;
}

#endif /* WSS_TESTDATA_H */
