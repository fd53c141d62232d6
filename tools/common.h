/* What every tool shares: usage errors (exit 2), input errors (exit 1) in one
 * line naming the file and the problem, number parsing, and mesh input that
 * also accepts procedural shapes ("shape:torus"). */
#ifndef WSS_TOOLS_COMMON_H
#define WSS_TOOLS_COMMON_H

#include "wss_codec.h"

#define WSS_EXIT_INPUT 1
#define WSS_EXIT_USAGE 2

/* Prints "tool: message" on stderr and exits with status 1. */
_Noreturn void wss_tool_fail(const char *tool, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Prints "tool: message" and "Try 'tool --help'." on stderr, exits with 2. */
_Noreturn void wss_tool_usage_error(const char *tool, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* An argument that no option of the tool took: an unknown option ("-x",
 * "--xyz") or the input, of which there is one (*in); usage errors exit 2. */
void wss_tool_operand(const char *tool, const char *a, const char **in);

/* Parses a whole decimal integer in [lo, hi]; 0 on success. */
int wss_tool_parse_long(const char *s, long lo, long hi, long *out);

/* Reads a mesh file, or makes a procedural shape for "shape:NAME" or
 * "shape:NAME:FACES". On failure err holds one line naming IN. */
int wss_tool_load_mesh(const char *in, WssMesh *m, char *err, size_t errlen);

/* As wss_tool_load_mesh, and a stream (IN ending in .wss) is decoded to its
 * semi-regular mesh at `level` (-1: the finest level it holds; a level the
 * stream does not hold is an error naming the levels it has). A truncated
 * stream decodes what it holds, as wss-decode does. */
int wss_tool_load_input(const char *in, int level, WssMesh *m, char *err, size_t errlen);

/* Prints s on stdout as a JSON string literal (quotes and escapes included). */
void wss_tool_json_string(const char *s);

#endif
