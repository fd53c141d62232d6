/* Error codes of the codec library and their descriptions. */
#include "wss_codec.h"

const char *wss_strerror(int code)
{
    switch (code) {
    case WSS_OK: return "success";
    case WSS_ERR_INVAL: return "invalid argument";
    case WSS_ERR_NOMEM: return "out of memory";
    case WSS_ERR_IO: return "cannot read or write the file";
    case WSS_ERR_PARSE: return "not a mesh in a known format";
    case WSS_ERR_EMPTY: return "the mesh has no faces";
    case WSS_ERR_NONFINITE: return "a coordinate is not a finite number";
    case WSS_ERR_INDEX: return "a face index is out of range";
    case WSS_ERR_DEGENERATE: return "a face is degenerate";
    case WSS_ERR_NONMANIFOLD_EDGE: return "the mesh has a non-manifold edge";
    case WSS_ERR_NONMANIFOLD_VERTEX: return "the mesh has a non-manifold vertex";
    case WSS_ERR_VALENCE: return "a vertex valence exceeds the supported maximum";
    case WSS_ERR_LIMIT: return "a size or level exceeds the supported maximum";
    case WSS_ERR_UNSUPPORTED: return "not supported by this build";
    case WSS_ERR_CORRUPT: return "the stream is damaged or not a WSS stream";
    }
    return "unknown error";
}
