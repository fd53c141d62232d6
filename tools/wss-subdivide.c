/* wss-subdivide: Loop-subdivide a triangle mesh with the codec's bit-exact
 * integer synthesis. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common.h"

static const char *const tool = "wss-subdivide";

static void usage(void)
{
    printf("Usage: %s IN -o OUT [--levels L] [--limit] [--bits B] [--base-faces N] [--md5]\n"
           "Loop-subdivides a triangle mesh with the codec's integer synthesis.\n\n"
           "  IN            OFF, OBJ, PLY or STL mesh, or shape:NAME[:FACES] for a\n"
           "                procedural shape (sphere, torus, box, disk, genus3)\n"
           "  -o OUT        output mesh; the format follows the extension (.off .obj .ply .stl)\n"
           "  --levels L    subdivision levels, 0 to %d (default 3)\n"
           "  --limit       write Loop limit positions instead of the level's control points\n"
           "  --bits B      lattice bits over the longest side of the box, 8 to 22 (default 16)\n"
           "  --base-faces N  first decimate IN to about N faces (quadric error metric)\n"
           "  --md5         print the md5 of the level's binary serialisation (see SPEC.md)\n"
           "  -h, --help    this text\n",
           tool, WSS_MAX_LEVELS);
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    long levels = 3, bits = 16, base_faces = 0;
    int limit = 0, md5 = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--levels") || !strcmp(a, "--bits") ||
                   !strcmp(a, "--base-faces")) {
            if (i + 1 >= argc)
                wss_tool_usage_error(tool, "%s needs a value", a);
            const char *v = argv[++i];
            if (!strcmp(a, "-o"))
                out = v;
            else if (!strcmp(a, "--levels") && wss_tool_parse_long(v, 0, WSS_MAX_LEVELS, &levels))
                wss_tool_usage_error(tool, "--levels must be a whole number from 0 to %d", WSS_MAX_LEVELS);
            else if (!strcmp(a, "--bits") && wss_tool_parse_long(v, 8, 22, &bits))
                wss_tool_usage_error(tool, "--bits must be a whole number from 8 to 22");
            else if (!strcmp(a, "--base-faces") && wss_tool_parse_long(v, 4, 100000000, &base_faces))
                wss_tool_usage_error(tool, "--base-faces must be a whole number from 4 up");
        } else if (!strcmp(a, "--limit")) {
            limit = 1;
        } else if (!strcmp(a, "--md5")) {
            md5 = 1;
        } else {
            wss_tool_operand(tool, a, &in);
        }
    }
    if (!in)
        wss_tool_usage_error(tool, "no input mesh");
    if (!out && !md5)
        wss_tool_usage_error(tool, "no output (-o OUT)");

    char err[1024] = "";
    WssMesh m = {0};
    if (wss_tool_load_mesh(in, &m, err, sizeof err))
        wss_tool_fail(tool, "%s", err);
    int rc = wss_mesh_validate(&m, in, err, sizeof err);
    if (!rc)
        rc = wss_mesh_compact(&m);
    if (rc)
        wss_tool_fail(tool, "%s", err[0] ? err : wss_strerror(rc));
    if (base_faces > 0 && base_faces < m.nf) {
        WssMesh d = {0};
        if ((rc = wss_decimate(&m, (int32_t)base_faces, &d, err, sizeof err)) != 0)
            wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
        fprintf(stderr, "%s: %s: decimated %d -> %d faces\n", tool, in, m.nf, d.nf);
        wss_mesh_free(&m);
        m = d;
    }

    WssLattice lat;
    WssSemiRegular *sr = NULL;
    const clock_t t0 = clock();
    if ((rc = wss_lattice_fit(&m, (int)bits, &lat)) != 0)
        wss_tool_fail(tool, "%s: %s", in, wss_strerror(rc));
    if ((rc = wss_sr_create(m.tri, m.nf, m.nv, (int)levels, &sr, err, sizeof err)) != 0)
        wss_tool_fail(tool, "%s: %s", in, err);
    int32_t *q = malloc(3 * (size_t)m.nv * sizeof *q);
    if (!q)
        wss_tool_fail(tool, "%s: out of memory", in);
    for (int32_t v = 0; v < m.nv; v++)
        wss_lattice_quantise(&lat, m.pos + 3 * (size_t)v, q + 3 * (size_t)v);
    rc = wss_sr_set_base(sr, q);
    free(q);
    for (int j = 0; j < levels && !rc; j++)
        rc = wss_loop_predict(sr, j);
    if (rc)
        wss_tool_fail(tool, "%s: %s", in, wss_strerror(rc));
    const double ms = 1000.0 * (double)(clock() - t0) / CLOCKS_PER_SEC;
    fprintf(stderr, "%s: %s: %d faces -> level %ld: %d vertices, %lld faces (%.1f ms)\n", tool, in,
            m.nf, levels, sr->nv[levels], (long long)sr->nf[levels], ms);
    if (md5) {
        uint8_t digest[16];
        char hex[33];
        wss_sr_md5(sr, (int)levels, digest, hex);
        printf("%s\n", hex);
    }
    if (out) {
        WssMesh o = {0};
        if ((rc = wss_sr_to_mesh(sr, &lat, (int)levels, limit, &o)) != 0)
            wss_tool_fail(tool, "%s: %s", in, wss_strerror(rc));
        if ((rc = wss_mesh_write(out, &o, err, sizeof err)) != 0)
            wss_tool_fail(tool, "%s", err[0] ? err : wss_strerror(rc));
        wss_mesh_free(&o);
    }
    wss_sr_free(sr);
    wss_mesh_free(&m);
    return 0;
}
