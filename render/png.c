/* PNG reading and writing through libpng (simplified API, libpng 1.6). */
#include "internal.h"

#include <png.h>
#include <stdlib.h>
#include <string.h>

int wss_png_write_rgba(const char *path, const uint32_t *rgba, int width, int height)
{
    if (!path || !rgba || width < 1 || height < 1)
        return WSS_ERR_INVAL;
    size_t n = (size_t)width * height;
    uint8_t *rgb = malloc(n * 3);
    if (!rgb)
        return WSS_ERR_NOMEM;
    for (size_t i = 0; i < n; i++) {
        rgb[3 * i] = (uint8_t)(rgba[i] & 0xff);
        rgb[3 * i + 1] = (uint8_t)(rgba[i] >> 8 & 0xff);
        rgb[3 * i + 2] = (uint8_t)(rgba[i] >> 16 & 0xff);
    }
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = (png_uint_32)width;
    img.height = (png_uint_32)height;
    img.format = PNG_FORMAT_RGB;
    int ok = png_image_write_to_file(&img, path, 0, rgb, width * 3, NULL);
    free(rgb);
    png_image_free(&img);
    return ok ? 0 : WSS_ERR_IO;
}

int wss_texture_load_png(WssTexture *t, const char *path)
{
    t->width = t->height = 0;
    t->texels = NULL;
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path))
        return WSS_ERR_IO;
    if (img.width < 1 || img.height < 1 || img.width > WSS_RENDER_MAX_TEXTURE ||
        img.height > WSS_RENDER_MAX_TEXTURE) {
        png_image_free(&img);
        return WSS_ERR_LIMIT;
    }
    img.format = PNG_FORMAT_RGBA;
    uint32_t *px = malloc((size_t)img.width * img.height * 4);
    if (!px) {
        png_image_free(&img);
        return WSS_ERR_NOMEM;
    }
    if (!png_image_finish_read(&img, NULL, px, 0, NULL)) {
        free(px);
        png_image_free(&img);
        return WSS_ERR_PARSE;
    }
    /* bytes R G B A in memory are the little-endian uint32 0xAABBGGRR */
    const uint8_t *b = (const uint8_t *)px;
    for (size_t i = 0; i < (size_t)img.width * img.height; i++) {
        const uint8_t *q = b + 4 * i;
        px[i] = (uint32_t)q[0] | (uint32_t)q[1] << 8 | (uint32_t)q[2] << 16 |
                (uint32_t)q[3] << 24;
    }
    t->texels = px;
    t->width = (int)img.width;
    t->height = (int)img.height;
    return 0;
}
