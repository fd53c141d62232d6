/* Scenes for the player: a small line-based text format, the camera path's
 * interpolation and the objects' placement per frame.
 *
 * Format (one directive per line, '#' starts a comment, words separated by
 * blanks; numbers are decimal; frames count from 0):
 *
 *   scene NAME                      a name for messages
 *   size W H                        frame size (default 640 480)
 *   shading flat|smooth|texture     untextured objects' shading (default smooth)
 *   fov DEG                         vertical field of view (default 45)
 *   clip NEAR FAR                   clipping distances (default 0.05 100)
 *   frames N                        path length (default: last key + 1)
 *   light directional|point X Y Z [R G B]
 *                                   in eye coordinates (the camera looks down -Z);
 *                                   none: the design notes' headlight
 *   camera FRAME EX EY EZ TX TY TZ [linear|ease]
 *                                   a key of the path: eye and target, +Y up
 *   object NAME SOURCE              a new object; SOURCE is a mesh file (OFF, OBJ,
 *                                   PLY, STL; encoded on first use and cached), a
 *                                   .wss stream, mesh:FILE (the test-mesh folder)
 *                                   or shape:NAME[:FACES]
 * and, for the last object named:
 *   levels L                        levels to encode to (default 3)
 *   base-faces N                    base mesh size when encoding (default: encoder's)
 *   fit D                           centre the mesh on its bounding box and scale
 *                                   its diagonal to D (before the placement)
 *   translate X Y Z | rotate DEG AX AY AZ | scale S
 *                                   placement: T * R * S
 *   spin DEG AX AY AZ               extra rotation of DEG per frame
 *   move FRAME X Y Z [linear|ease]  a key of a translation added to the placement
 *   appear FRAME                    the object exists from FRAME on (abrupt entries)
 *   texture checker [SIZE CELL] | texture FILE.png
 *                                   drawn textured, planar coordinates over x and y
 *   color R G B                     diffuse material (default 0.8 0.8 0.8)
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wss_player.h"

#define MAXWORDS 16
#define PI 3.14159265358979323846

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

static int num(const char *s, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

static int whole(const char *s, long lo, long hi, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

/* Resolves a file name of the scene into out. */
static int resolve(const char *name, const char *dir, const char *mesh_dir, char *out,
                   size_t len)
{
    int n;
    if (!strncmp(name, "shape:", 6))
        n = snprintf(out, len, "%s", name);
    else if (!strncmp(name, "mesh:", 5))
        n = mesh_dir ? snprintf(out, len, "%s/%s", mesh_dir, name + 5)
                     : snprintf(out, len, "%s", name); /* left for the loader to refuse */
    else if (name[0] == '/' || !dir || !dir[0])
        n = snprintf(out, len, "%s", name);
    else
        n = snprintf(out, len, "%s/%s", dir, name);
    return n < 0 || (size_t)n >= len ? -1 : 0;
}

typedef struct Parser {
    const char *what;
    int line;
    char *err;
    size_t errlen;
} Parser;

#define FAIL(p, ...)                                                                      \
    do {                                                                                  \
        char msg_[512];                                                                   \
        snprintf(msg_, sizeof msg_, __VA_ARGS__);                                         \
        say((p)->err, (p)->errlen, "%s:%d: %s", (p)->what, (p)->line, msg_);              \
        return WSS_ERR_PARSE;                                                             \
    } while (0)

/* Reads words w[first..first+n-1] as numbers. */
static int nums(Parser *p, char **w, int nw, int first, int n, double *out, const char *usage)
{
    if (nw < first + n)
        FAIL(p, "'%s' needs %s", w[0], usage);
    for (int i = 0; i < n; i++)
        if (num(w[first + i], &out[i]))
            FAIL(p, "'%s': '%s' is not a number (%s)", w[0], w[first + i], usage);
    return 0;
}

static int ease_word(Parser *p, char **w, int nw, int at, WssEase *e)
{
    *e = WSS_EASE_LINEAR;
    if (nw <= at)
        return 0;
    if (nw > at + 1)
        FAIL(p, "'%s': unexpected '%s'", w[0], w[at + 1]);
    if (!strcmp(w[at], "linear"))
        *e = WSS_EASE_LINEAR;
    else if (!strcmp(w[at], "ease"))
        *e = WSS_EASE_SMOOTH;
    else
        FAIL(p, "'%s': '%s' must be linear or ease", w[0], w[at]);
    return 0;
}

static int add_key(Parser *p, WssSceneKey *keys, int *n, const char *what, long frame,
                   const double *v, int dim, WssEase e)
{
    if (*n >= WSS_SCENE_MAX_KEYS)
        FAIL(p, "more than %d %s keys", WSS_SCENE_MAX_KEYS, what);
    if (*n > 0 && frame <= keys[*n - 1].frame)
        FAIL(p, "%s key at frame %ld does not follow the previous one (frame %d)", what, frame,
             keys[*n - 1].frame);
    WssSceneKey *k = &keys[(*n)++];
    memset(k, 0, sizeof *k);
    k->frame = (int)frame;
    memcpy(k->v, v, (size_t)dim * sizeof *v);
    k->ease = e;
    return 0;
}

static int axis_ok(const double a[3])
{
    return a[0] * a[0] + a[1] * a[1] + a[2] * a[2] > 1e-20;
}

static void object_defaults(WssSceneObject *o)
{
    memset(o, 0, sizeof *o);
    o->levels = 3;
    o->rotate_axis[1] = 1;
    o->spin_axis[1] = 1;
    o->scale = 1;
    o->fit_scale = 1;
    o->checker_size = 128, o->checker_cell = 16;
    o->color[0] = o->color[1] = o->color[2] = 0.8f;
}

/* One directive (already split into words). */
static int directive(Parser *p, char **w, int nw, const char *dir, const char *mesh_dir,
                     WssScene *sc, int *frames_set)
{
    const char *k = w[0];
    double v[7];
    long n, m;
    WssSceneObject *o = sc->nobj > 0 ? &sc->obj[sc->nobj - 1] : NULL;
    if (!strcmp(k, "scene")) {
        if (nw != 2)
            FAIL(p, "'scene' needs one name");
        snprintf(sc->name, sizeof sc->name, "%s", w[1]);
    } else if (!strcmp(k, "size")) {
        if (nw != 3 || whole(w[1], 1, WSS_RENDER_MAX_SIZE, &n) ||
            whole(w[2], 1, WSS_RENDER_MAX_SIZE, &m))
            FAIL(p, "'size' needs a width and a height from 1 to %d", WSS_RENDER_MAX_SIZE);
        sc->width = (int)n, sc->height = (int)m;
    } else if (!strcmp(k, "shading")) {
        if (nw != 2)
            FAIL(p, "'shading' needs flat, smooth or texture");
        if (!strcmp(w[1], "flat"))
            sc->shading = WSS_SHADE_FLAT;
        else if (!strcmp(w[1], "smooth"))
            sc->shading = WSS_SHADE_SMOOTH;
        else if (!strcmp(w[1], "texture"))
            sc->shading = WSS_SHADE_TEXTURE;
        else
            FAIL(p, "'shading': '%s' must be flat, smooth or texture", w[1]);
    } else if (!strcmp(k, "fov")) {
        if (nw != 2 || num(w[1], v) || v[0] <= 1 || v[0] >= 179)
            FAIL(p, "'fov' needs an angle in degrees between 1 and 179");
        sc->fov_deg = v[0];
    } else if (!strcmp(k, "clip")) {
        if (nw != 3 || nums(p, w, nw, 1, 2, v, "NEAR FAR") || v[0] <= 0 || v[1] <= v[0])
            FAIL(p, "'clip' needs 0 < NEAR < FAR");
        sc->znear = v[0], sc->zfar = v[1];
    } else if (!strcmp(k, "frames")) {
        if (nw != 2 || whole(w[1], 1, 10000000, &n))
            FAIL(p, "'frames' needs a count from 1 to 10000000");
        sc->frames = (int)n;
        *frames_set = 1;
    } else if (!strcmp(k, "light")) {
        if (sc->nlights >= WSS_RENDER_MAX_LIGHTS)
            FAIL(p, "more than %d lights", WSS_RENDER_MAX_LIGHTS);
        if (nw != 5 && nw != 8)
            FAIL(p, "'light' needs directional|point X Y Z [R G B]");
        WssLight *l = &sc->lights[sc->nlights];
        if (!strcmp(w[1], "directional"))
            l->type = WSS_LIGHT_DIRECTIONAL;
        else if (!strcmp(w[1], "point"))
            l->type = WSS_LIGHT_POINT;
        else
            FAIL(p, "'light': '%s' must be directional or point", w[1]);
        if (nums(p, w, nw, 2, nw - 2, v, "X Y Z [R G B]"))
            return WSS_ERR_PARSE;
        for (int i = 0; i < 3; i++)
            l->position[i] = (float)v[i];
        for (int i = 0; i < 3; i++)
            l->diffuse[i] = l->specular[i] = nw == 8 ? (float)v[3 + i] : 1.0f;
        sc->nlights++;
    } else if (!strcmp(k, "camera")) {
        if (nw < 8 || whole(w[1], 0, 10000000, &n))
            FAIL(p, "'camera' needs FRAME EX EY EZ TX TY TZ [linear|ease]");
        WssEase e;
        if (nums(p, w, nw, 2, 6, v, "FRAME EX EY EZ TX TY TZ [linear|ease]") ||
            ease_word(p, w, nw, 8, &e))
            return WSS_ERR_PARSE;
        if (v[0] == v[3] && v[1] == v[4] && v[2] == v[5])
            FAIL(p, "'camera': the eye and the target are the same point");
        return add_key(p, sc->cam, &sc->ncam, "camera", n, v, 6, e);
    } else if (!strcmp(k, "object")) {
        if (nw != 3)
            FAIL(p, "'object' needs a NAME and a SOURCE");
        if (sc->nobj >= WSS_SCENE_MAX_OBJECTS)
            FAIL(p, "more than %d objects", WSS_SCENE_MAX_OBJECTS);
        o = &sc->obj[sc->nobj++];
        object_defaults(o);
        snprintf(o->name, sizeof o->name, "%s", w[1]);
        if (resolve(w[2], dir, mesh_dir, o->source, sizeof o->source))
            FAIL(p, "'object': the source name is too long");
    } else {
        static const char *const per_object[] = { "levels", "base-faces", "translate", "rotate",
                                                  "scale", "spin", "move", "appear",
                                                  "texture", "color", "fit" };
        int known = 0;
        for (size_t i = 0; i < sizeof per_object / sizeof *per_object; i++)
            known |= !strcmp(k, per_object[i]);
        if (!known)
            FAIL(p, "unknown directive '%s'", k);
        if (!o)
            FAIL(p, "'%s' comes before any 'object'", k);
        if (!strcmp(k, "levels")) {
            if (nw != 2 || whole(w[1], 0, WSS_MAX_LEVELS, &n))
                FAIL(p, "'levels' needs a level from 0 to %d", WSS_MAX_LEVELS);
            o->levels = (int)n;
        } else if (!strcmp(k, "base-faces")) {
            if (nw != 2 || whole(w[1], 4, 10000000, &n))
                FAIL(p, "'base-faces' needs a face count from 4 to 10000000");
            o->base_faces = (int)n;
        } else if (!strcmp(k, "translate")) {
            if (nw != 4 || nums(p, w, nw, 1, 3, o->translate, "X Y Z"))
                FAIL(p, "'translate' needs X Y Z");
        } else if (!strcmp(k, "rotate") || !strcmp(k, "spin")) {
            if (nw != 5 || nums(p, w, nw, 1, 4, v, "DEG AX AY AZ") || !axis_ok(v + 1))
                FAIL(p, "'%s' needs DEG AX AY AZ with a non-zero axis", k);
            double *deg = !strcmp(k, "rotate") ? &o->rotate_deg : &o->spin_deg;
            double *ax = !strcmp(k, "rotate") ? o->rotate_axis : o->spin_axis;
            *deg = v[0];
            memcpy(ax, v + 1, 3 * sizeof *v);
        } else if (!strcmp(k, "fit")) {
            if (nw != 2 || num(w[1], v) || !(v[0] > 0))
                FAIL(p, "'fit' needs a diagonal > 0");
            o->fit = v[0];
        } else if (!strcmp(k, "scale")) {
            if (nw != 2 || num(w[1], v) || !(v[0] > 0))
                FAIL(p, "'scale' needs a factor > 0");
            o->scale = v[0];
        } else if (!strcmp(k, "move")) {
            if (nw < 5 || whole(w[1], 0, 10000000, &n))
                FAIL(p, "'move' needs FRAME X Y Z [linear|ease]");
            WssEase e;
            if (nums(p, w, nw, 2, 3, v, "FRAME X Y Z [linear|ease]") ||
                ease_word(p, w, nw, 5, &e))
                return WSS_ERR_PARSE;
            return add_key(p, o->moves, &o->nmoves, "move", n, v, 3, e);
        } else if (!strcmp(k, "appear")) {
            if (nw != 2 || whole(w[1], 0, 10000000, &n))
                FAIL(p, "'appear' needs a frame number");
            o->appear = (int)n;
        } else if (!strcmp(k, "texture")) {
            if (nw < 2)
                FAIL(p, "'texture' needs checker [SIZE CELL] or a PNG file");
            o->textured = 1;
            if (!strcmp(w[1], "checker")) {
                o->texture[0] = '\0';
                if (nw != 2 && (nw != 4 || whole(w[2], 2, WSS_RENDER_MAX_TEXTURE, &n) ||
                                whole(w[3], 1, WSS_RENDER_MAX_TEXTURE, &m)))
                    FAIL(p, "'texture checker' takes SIZE (2 to %d) and CELL texels",
                         WSS_RENDER_MAX_TEXTURE);
                if (nw == 4)
                    o->checker_size = (int)n, o->checker_cell = (int)m;
            } else {
                if (nw != 2)
                    FAIL(p, "'texture' takes one PNG file");
                if (resolve(w[1], dir, mesh_dir, o->texture, sizeof o->texture))
                    FAIL(p, "'texture': the file name is too long");
            }
        } else { /* color */
            if (nw != 4 || nums(p, w, nw, 1, 3, v, "R G B"))
                FAIL(p, "'color' needs R G B");
            for (int i = 0; i < 3; i++) {
                if (v[i] < 0 || v[i] > 1)
                    FAIL(p, "'color': components are from 0 to 1");
                o->color[i] = (float)v[i];
            }
        }
    }
    return 0;
}

int wss_scene_parse(const char *text, const char *what, const char *dir, const char *mesh_dir,
                    WssScene *sc, char *err, size_t errlen)
{
    memset(sc, 0, sizeof *sc);
    sc->width = 640, sc->height = 480;
    sc->shading = WSS_SHADE_SMOOTH;
    sc->fov_deg = 45;
    sc->znear = 0.05, sc->zfar = 100;
    Parser p = { .what = what ? what : "scene", .line = 0, .err = err, .errlen = errlen };
    snprintf(sc->name, sizeof sc->name, "%s", p.what);
    int frames_set = 0;
    const char *s = text;
    while (*s) {
        p.line++;
        const char *eol = strchr(s, '\n');
        size_t len = eol ? (size_t)(eol - s) : strlen(s);
        char buf[2048];
        if (len >= sizeof buf) {
            say(err, errlen, "%s:%d: line longer than %zu characters", p.what, p.line,
                sizeof buf - 1);
            return WSS_ERR_PARSE;
        }
        memcpy(buf, s, len);
        buf[len] = '\0';
        s = eol ? eol + 1 : s + len;
        char *hash = strchr(buf, '#');
        if (hash)
            *hash = '\0';
        char *w[MAXWORDS];
        int nw = 0;
        for (char *t = strtok(buf, " \t\r"); t; t = strtok(NULL, " \t\r")) {
            if (nw == MAXWORDS) {
                say(err, errlen, "%s:%d: more than %d words", p.what, p.line, MAXWORDS);
                return WSS_ERR_PARSE;
            }
            w[nw++] = t;
        }
        if (nw == 0)
            continue;
        int rc = directive(&p, w, nw, dir, mesh_dir, sc, &frames_set);
        if (rc)
            return rc;
    }
    if (sc->ncam == 0) {
        say(err, errlen, "%s: no camera key (add 'camera FRAME EX EY EZ TX TY TZ')", p.what);
        return WSS_ERR_PARSE;
    }
    if (sc->nobj == 0) {
        say(err, errlen, "%s: no object", p.what);
        return WSS_ERR_PARSE;
    }
    if (!frames_set) {
        int last = sc->cam[sc->ncam - 1].frame;
        for (int i = 0; i < sc->nobj; i++) {
            const WssSceneObject *o = &sc->obj[i];
            if (o->nmoves && o->moves[o->nmoves - 1].frame > last)
                last = o->moves[o->nmoves - 1].frame;
            if (o->appear > last)
                last = o->appear;
        }
        sc->frames = last + 1;
    }
    return 0;
}

int wss_scene_read(const char *path, const char *mesh_dir, WssScene *sc, char *err,
                   size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        say(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return WSS_ERR_IO;
    }
    size_t cap = 1 << 16, len = 0;
    char *text = malloc(cap + 1);
    if (!text) {
        fclose(f);
        return WSS_ERR_NOMEM;
    }
    size_t got;
    while ((got = fread(text + len, 1, cap - len, f)) > 0) {
        len += got;
        if (len == cap) {
            if (cap >= (size_t)1 << 24) {
                free(text);
                fclose(f);
                say(err, errlen, "%s: larger than 16 MiB, not a scene", path);
                return WSS_ERR_PARSE;
            }
            char *t = realloc(text, 2 * cap + 1);
            if (!t) {
                free(text);
                fclose(f);
                return WSS_ERR_NOMEM;
            }
            text = t, cap *= 2;
        }
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(text);
        say(err, errlen, "%s: read error", path);
        return WSS_ERR_IO;
    }
    text[len] = '\0';
    if (memchr(text, '\0', len)) {
        free(text);
        say(err, errlen, "%s: binary data, not a scene", path);
        return WSS_ERR_PARSE;
    }
    char dir[WSS_SCENE_PATH_MAX];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    int rc = wss_scene_parse(text, path, dir, mesh_dir, sc, err, errlen);
    free(text);
    return rc;
}

/* ------------------------------------------------------------ animation */

void wss_scene_keys_at(const WssSceneKey *k, int n, int dim, double frame, double *out)
{
    if (frame <= k[0].frame || n == 1) {
        memcpy(out, k[0].v, (size_t)dim * sizeof *out);
        return;
    }
    if (frame >= k[n - 1].frame) {
        memcpy(out, k[n - 1].v, (size_t)dim * sizeof *out);
        return;
    }
    int i = 0;
    while (i + 1 < n && k[i + 1].frame <= frame)
        i++;
    double t = (frame - k[i].frame) / (double)(k[i + 1].frame - k[i].frame);
    if (k[i].ease == WSS_EASE_SMOOTH)
        t = t * t * (3 - 2 * t);
    for (int d = 0; d < dim; d++)
        out[d] = k[i].v[d] + t * (k[i + 1].v[d] - k[i].v[d]);
}

static void normalise(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        v[0] /= l, v[1] /= l, v[2] /= l;
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

void wss_scene_camera(const WssScene *sc, double frame, WssCamera *cam)
{
    double v[6];
    wss_scene_keys_at(sc->cam, sc->ncam, 6, frame, v);
    const double *eye = v, *target = v + 3;
    double f[3] = { target[0] - eye[0], target[1] - eye[1], target[2] - eye[2] };
    normalise(f);
    double up[3] = { 0, 1, 0 };
    if (fabs(f[1]) > 0.999) /* looking straight up or down: +Z is up instead */
        up[1] = 0, up[2] = 1;
    double s[3], u[3];
    cross(f, up, s);
    normalise(s);
    cross(s, f, u);
    memset(cam, 0, sizeof *cam);
    float *m = cam->view;
    for (int c = 0; c < 3; c++) {
        m[c * 4 + 0] = (float)s[c];
        m[c * 4 + 1] = (float)u[c];
        m[c * 4 + 2] = (float)-f[c];
    }
    m[12] = (float)-(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
    m[13] = (float)-(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]);
    m[14] = (float)(f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]);
    m[15] = 1.0f;
    double t = sc->znear * tan(sc->fov_deg * PI / 360.0);
    double r = t * sc->width / (double)sc->height;
    wss_frustum(-r, r, -t, t, sc->znear, sc->zfar, cam->proj);
    cam->znear = (float)sc->znear, cam->zfar = (float)sc->zfar;
}

/* Rotation by deg about axis a (Rodrigues), as a 3x3 row-major matrix. */
static void rotation(double deg, const double a_in[3], double r[9])
{
    double a[3] = { a_in[0], a_in[1], a_in[2] };
    normalise(a);
    double c = cos(deg * PI / 180), s = sin(deg * PI / 180), t = 1 - c;
    r[0] = t * a[0] * a[0] + c, r[1] = t * a[0] * a[1] - s * a[2];
    r[2] = t * a[0] * a[2] + s * a[1];
    r[3] = t * a[0] * a[1] + s * a[2], r[4] = t * a[1] * a[1] + c;
    r[5] = t * a[1] * a[2] - s * a[0];
    r[6] = t * a[0] * a[2] - s * a[1], r[7] = t * a[1] * a[2] + s * a[0];
    r[8] = t * a[2] * a[2] + c;
}

void wss_scene_object_model(const WssSceneObject *o, double frame, float model[16])
{
    double a[9], b[9], r[9];
    rotation(o->spin_deg * frame, o->spin_axis, a);
    rotation(o->rotate_deg, o->rotate_axis, b);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
    double t[3] = { o->translate[0], o->translate[1], o->translate[2] };
    if (o->nmoves) {
        double mv[3];
        wss_scene_keys_at(o->moves, o->nmoves, 3, frame, mv);
        for (int k = 0; k < 3; k++)
            t[k] += mv[k];
    }
    double sc = o->scale * (o->fit_scale > 0 ? o->fit_scale : 1.0);
    memset(model, 0, 16 * sizeof *model);
    for (int i = 0; i < 3; i++) {
        double off = 0;
        for (int j = 0; j < 3; j++) {
            model[j * 4 + i] = (float)(r[i * 3 + j] * sc);
            off += r[i * 3 + j] * sc * o->pivot[j];
        }
        model[12 + i] = (float)(t[i] - off);
    }
    model[15] = 1.0f;
}

void wss_scene_object_fit(WssSceneObject *o, const double lo[3], const double hi[3])
{
    if (!(o->fit > 0))
        return;
    double d = 0;
    for (int k = 0; k < 3; k++) {
        o->pivot[k] = 0.5 * (lo[k] + hi[k]);
        d += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    }
    d = sqrt(d);
    o->fit_scale = d > 0 ? o->fit / d : 1.0;
}

int wss_scene_object_present(const WssSceneObject *o, int frame) { return frame >= o->appear; }
