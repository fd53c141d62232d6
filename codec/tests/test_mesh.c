/* Mesh reading, writing and validation: every error path with the exact code
 * and a message naming the file, round trips in each format, polygon
 * splitting, compaction, and the real meshes when they are present. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../../tools/check.h"
#include "../../tools/testdata.h"
#include "wss_codec.h"

static char dir[256];

static const char *put(const char *name, const void *data, size_t len)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, len, f) != len || fclose(f) != 0) {
        fprintf(stderr, "cannot write %s\n", path);
        exit(1);
    }
    return path;
}

static const char *put_text(const char *name, const char *text)
{
    return put(name, text, strlen(text));
}

/* Reads a file that must fail with `code`, the message naming the file. */
static void expect_fail(const char *name, const char *text, int code)
{
    const char *path = text ? put_text(name, text) : name;
    WssMesh m = {1, 1, NULL, NULL};
    char err[512] = "";
    int r = wss_mesh_read(path, &m, err, sizeof err);
    CHECK(r == code, "%s: got %d (%s) instead of %d (%s)", name, r, err, code,
          wss_strerror(code));
    CHECK(strstr(err, path) == err && strlen(err) > strlen(path) + 2,
          "%s: message '%s' does not start with the file", name, err);
    CHECK(m.nv == 0 && m.nf == 0 && !m.pos && !m.tri, "%s: mesh not left empty", name);
}

static void expect_ok(const char *path, WssMesh *m)
{
    char err[512] = "";
    int r = wss_mesh_read(path, m, err, sizeof err);
    CHECK(r == 0, "%s: %s", path, err);
}

static void error_paths(void)
{
    char missing[300];
    snprintf(missing, sizeof missing, "%s/missing.off", dir);
    expect_fail(missing, NULL, WSS_ERR_IO);
    expect_fail("mesh.xyz", "1 2 3\n", WSS_ERR_UNSUPPORTED);

    /* OFF */
    expect_fail("text.off", "this is not a mesh\n", WSS_ERR_PARSE);
    expect_fail("badnum.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", WSS_ERR_PARSE);
    expect_fail("short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", WSS_ERR_PARSE);
    expect_fail("badcount.off", "OFF\n3000000 1 0\n0 0 0\n", WSS_ERR_PARSE);
    expect_fail("empty.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", WSS_ERR_EMPTY);
    expect_fail("nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", WSS_ERR_NONFINITE);
    expect_fail("inf.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 -inf 0\n3 0 1 2\n", WSS_ERR_NONFINITE);
    expect_fail("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", WSS_ERR_INDEX);
    expect_fail("negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", WSS_ERR_INDEX);
    expect_fail("repeat.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n", WSS_ERR_DEGENERATE);
    expect_fail("twocorner.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", WSS_ERR_DEGENERATE);
    expect_fail("flat.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n", WSS_ERR_DEGENERATE);
    static const char five[] = "0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n";
    char buf[512];
    snprintf(buf, sizeof buf, "OFF\n5 3 0\n%s3 0 1 2\n3 1 0 3\n3 0 1 4\n", five);
    expect_fail("threefaces.off", buf, WSS_ERR_NONMANIFOLD_EDGE);
    snprintf(buf, sizeof buf, "OFF\n5 2 0\n%s3 0 1 2\n3 0 1 3\n", five);
    expect_fail("samedir.off", buf, WSS_ERR_NONMANIFOLD_EDGE);
    expect_fail("bowtie.off",
                "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n-1 0 0\n-1 -1 0\n3 0 1 2\n3 0 3 4\n",
                WSS_ERR_NONMANIFOLD_VERTEX);

    /* OBJ */
    expect_fail("text.obj", "v 0 0 0\nv 1 0 0\nv 0 one 0\nf 1 2 3\n", WSS_ERR_PARSE);
    expect_fail("badface.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n", WSS_ERR_PARSE);
    expect_fail("empty.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", WSS_ERR_EMPTY);
    expect_fail("nan.obj", "v 0 0 0\nv NaN 0 0\nv 0 1 0\nf 1 2 3\n", WSS_ERR_NONFINITE);
    expect_fail("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n", WSS_ERR_NONFINITE);
    expect_fail("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", WSS_ERR_INDEX);
    expect_fail("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", WSS_ERR_INDEX);
    expect_fail("negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", WSS_ERR_INDEX);
    expect_fail("repeat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n", WSS_ERR_DEGENERATE);

    /* PLY */
    static const char plyhead[] = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nelement face 1\n"
                                  "property list uchar int vertex_indices\nend_header\n";
    snprintf(buf, sizeof buf, "%s0 0 0\n1 0 0\n0 1 0\n", plyhead);
    expect_fail("short.ply", buf, WSS_ERR_PARSE);
    snprintf(buf, sizeof buf, "%s0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", plyhead);
    expect_fail("text.ply", buf, WSS_ERR_PARSE);
    snprintf(buf, sizeof buf, "%s0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", plyhead);
    expect_fail("nan.ply", buf, WSS_ERR_NONFINITE);
    snprintf(buf, sizeof buf, "%s0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", plyhead);
    expect_fail("range.ply", buf, WSS_ERR_INDEX);
    snprintf(buf, sizeof buf, "%s0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", plyhead);
    expect_fail("negative.ply", buf, WSS_ERR_INDEX);
    expect_fail("nomagic.ply", "format ascii 1.0\n", WSS_ERR_PARSE);

    /* STL: a binary file whose second facet has two equal corners; OpenMesh's
     * reader drops such facets, which must not go unnoticed. */
    unsigned char stl[84 + 2 * 50];
    memset(stl, 0, sizeof stl);
    stl[80] = 2;
    float corners[2][9] = {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 0, 0, 0, 0, 0, 0, 1}};
    for (int f = 0; f < 2; f++)
        memcpy(stl + 84 + 50 * f + 12, corners[f], sizeof corners[f]);
    put("degenerate.stl", stl, sizeof stl);
    char stlpath[300];
    snprintf(stlpath, sizeof stlpath, "%s/degenerate.stl", dir);
    expect_fail(stlpath, NULL, WSS_ERR_DEGENERATE);
    expect_fail("text.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                "vertex 0 1 q\nendloop\nendfacet\nendsolid x\n", WSS_ERR_PARSE);

    /* the validator's own argument checks */
    char err[256];
    WssMesh none = {0, 0, NULL, NULL};
    CHECK(wss_mesh_validate(&none, "x", err, sizeof err) == WSS_ERR_EMPTY, "%s", err);
    CHECK(wss_mesh_validate(NULL, "x", err, sizeof err) == WSS_ERR_INVAL, "%s", err);
}

static int same_mesh(const WssMesh *a, const WssMesh *b)
{
    return a->nv == b->nv && a->nf == b->nf &&
           memcmp(a->pos, b->pos, (size_t)a->nv * 3 * sizeof *a->pos) == 0 &&
           memcmp(a->tri, b->tri, (size_t)a->nf * 3 * sizeof *a->tri) == 0;
}

static int leftovers(void)
{
    int n = 0;
    DIR *d = opendir(dir);
    for (struct dirent *e; d && (e = readdir(d));)
        if (e->d_name[0] == '.' && strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            n++;
    if (d)
        closedir(d);
    return n;
}

static void round_trips(void)
{
    WssMesh src;
    CHECK(wss_shape_make(WSS_SHAPE_TORUS, 300, &src) == 0, "torus");
    /* coordinates that need all 17 digits, and a tiny and a huge one */
    for (int32_t i = 0; i < 3 * src.nv; i++)
        src.pos[i] = src.pos[i] * (1.0 + 1.0 / 3.0) + 1e-9 / 7.0;
    src.pos[0] = 1e-300;
    src.pos[1] = -3.0e250 / 7.0;
    static const char *const ext[] = {"off", "obj", "ply", "stl"};
    for (int k = 0; k < 4; k++) {
        char path[300], err[512];
        snprintf(path, sizeof path, "%s/round.%s", dir, ext[k]);
        int r = wss_mesh_write(path, &src, err, sizeof err);
        CHECK(r == 0, "%s", err);
        WssMesh back;
        expect_ok(path, &back);
        if (k < 3) {
            CHECK(same_mesh(&src, &back), "%s: round trip differs", path);
        } else {
            /* STL keeps no indices: the same triangles with the same corners */
            int same = back.nf == src.nf && back.nv == src.nv;
            for (int32_t c = 0; same && c < 3 * src.nf; c++)
                same = memcmp(src.pos + 3 * src.tri[c], back.pos + 3 * back.tri[c],
                              3 * sizeof(double)) == 0;
            CHECK(same, "%s: round trip differs (%d/%d vertices)", path, back.nv, src.nv);
        }
        wss_mesh_free(&back);
    }
    CHECK(leftovers() == 0, "temporary files left behind");

    /* failed writes leave no file behind */
    char path[300], err[512];
    snprintf(path, sizeof path, "%s/no/such/dir/x.off", dir);
    CHECK(wss_mesh_write(path, &src, err, sizeof err) == WSS_ERR_IO && strstr(err, path), "%s",
          err);
    snprintf(path, sizeof path, "%s/x.dxf", dir);
    CHECK(wss_mesh_write(path, &src, err, sizeof err) == WSS_ERR_UNSUPPORTED, "%s", err);
    snprintf(path, sizeof path, "%s/bad.off", dir);
    src.tri[5] = src.nv;
    CHECK(wss_mesh_write(path, &src, err, sizeof err) == WSS_ERR_INDEX, "%s", err);
    CHECK(access(path, F_OK) != 0 && leftovers() == 0, "failed write left a file");
    wss_mesh_free(&src);

    /* binary STL (single precision) through OpenMesh's reader */
    unsigned char stl[84 + 2 * 50];
    memset(stl, 0, sizeof stl);
    stl[80] = 2;
    float corners[2][9] = {{0, 0, 0, 1.5f, 0, 0, 0, 1, 0}, {1.5f, 0, 0, 1, 1, 0, 0, 1, 0}};
    for (int f = 0; f < 2; f++)
        memcpy(stl + 84 + 50 * f + 12, corners[f], sizeof corners[f]);
    WssMesh b;
    expect_ok(put("square.stl", stl, sizeof stl), &b);
    CHECK(b.nv == 4 && b.nf == 2, "binary STL: %d vertices, %d faces", b.nv, b.nf);
    for (int f = 0; f < b.nf && b.nf == 2; f++)
        for (int c = 0; c < 9; c++)
            CHECK(b.pos[3 * b.tri[3 * f + c / 3] + c % 3] == corners[f][c], "binary STL corner");
    wss_mesh_free(&b);
}

static void polygons_and_compaction(void)
{
    WssMesh m;
    /* a quad, a comment, and an unused vertex */
    expect_ok(put_text("quad.off", "OFF\n# a square\n5 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
                                   "9 9 9\n4 0 1 2 3\n"),
              &m);
    static const int32_t want[6] = {0, 1, 2, 0, 2, 3};
    CHECK(m.nf == 2 && memcmp(m.tri, want, sizeof want) == 0, "quad split into %d faces", m.nf);
    CHECK(m.nv == 5, "unused vertex kept by the reader");
    wss_mesh_free(&m);

    expect_ok(put_text("quad.obj", "v 0 0 0\nv 9 9 9\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                   "f 1/1 3/2 4/3 5/4\n"),
              &m);
    static const int32_t want_obj[6] = {0, 2, 3, 0, 3, 4};
    CHECK(m.nf == 2 && memcmp(m.tri, want_obj, sizeof want_obj) == 0, "OBJ quad");
    CHECK(wss_mesh_compact(&m) == 0 && m.nv == 4, "compact: %d vertices", m.nv);
    static const int32_t compacted[6] = {0, 1, 2, 0, 2, 3};
    static const double pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    CHECK(memcmp(m.tri, compacted, sizeof compacted) == 0 && memcmp(m.pos, pos, sizeof pos) == 0,
          "compact renumbering");
    char err[256];
    CHECK(wss_mesh_validate(&m, "quad", err, sizeof err) == 0, "%s", err);
    WssMesh c;
    CHECK(wss_mesh_copy(&c, &m) == 0 && same_mesh(&c, &m), "copy");
    double lo[3], hi[3];
    wss_mesh_bounds(&c, lo, hi);
    CHECK(lo[0] == 0 && lo[1] == 0 && hi[0] == 1 && hi[1] == 1 && hi[2] == 0, "bounds");
    wss_mesh_free(&c);
    wss_mesh_free(&m);
    CHECK(m.pos == NULL && m.nv == 0, "free zeroes");
}

/* Counts from the file's own header line (OFF, then "nv nf ne"). */
static int off_header(const char *path, int *nv, int *nf)
{
    FILE *f = fopen(path, "r");
    char word[16];
    int ok = f && fscanf(f, "%15s %d %d", word, nv, nf) == 3 && strcmp(word, "OFF") == 0;
    if (f)
        fclose(f);
    return ok;
}

static void real_meshes(void)
{
    static const char *const names[] = {"bunny00.off", "elephant.off", "fandisk.off"};
    int found = 0;
    for (int i = 0; i < 3; i++) {
        char path[4096];
        int nv, nf;
        if (wss_testdata_mesh(names[i], path, sizeof path) != 0)
            continue;
        found++;
        CHECK(off_header(path, &nv, &nf), "%s: no OFF header", path);
        WssMesh m;
        expect_ok(path, &m);
        /* these files are all-triangle: faces in the header = triangles */
        CHECK(m.nv == nv && m.nf == nf, "%s: %d/%d vertices, %d/%d faces", names[i], m.nv, nv,
              m.nf, nf);
        wss_mesh_free(&m);
    }
    if (!found)
        printf("real meshes absent (tools/fetch-meshes.sh fetches them): not checked\n");
}

int main(void)
{
    const char *tmp = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/wss-test-mesh-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    error_paths();
    round_trips();
    polygons_and_compaction();
    real_meshes();

    /* clean up the temporary folder */
    DIR *d = opendir(dir);
    for (struct dirent *e; d && (e = readdir(d));) {
        char p[600];
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
            snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
            unlink(p);
        }
    }
    if (d)
        closedir(d);
    rmdir(dir);
    if (failures)
        fprintf(stderr, "%d checks failed\n", failures);
    return failures ? 1 : 0;
}
