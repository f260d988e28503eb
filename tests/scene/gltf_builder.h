/* Builds small glTF files for the scene tests: binary data goes into one
 * buffer (a base64 data URI, or an external file), each array becomes a
 * buffer view and an accessor; the caller supplies meshes, nodes, scenes and
 * materials as JSON text. */
#ifndef PRT_TESTS_SCENE_GLTF_BUILDER_H
#define PRT_TESTS_SCENE_GLTF_BUILDER_H

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct gltf_builder {
    unsigned char bin[1 << 16];
    size_t size;
    char views[1 << 14], accessors[1 << 14];
    int view_count, accessor_count;
} gltf_builder;

#define GLTF_FLOAT 5126
#define GLTF_UBYTE 5121
#define GLTF_USHORT 5123
#define GLTF_UINT 5125

/* Appends data as a buffer view and an accessor; returns the accessor index.
 * extra is appended inside the accessor object (e.g. "\"normalized\": true"). */
static int gb_accessor(gltf_builder *g, const void *data, size_t bytes, int ctype, const char *type, int count,
                       const char *extra)
{
    while (g->size % 4)
        g->bin[g->size++] = 0;
    memcpy(g->bin + g->size, data, bytes);
    size_t vl = strlen(g->views), al = strlen(g->accessors);
    snprintf(g->views + vl, sizeof g->views - vl, "%s{\"buffer\": 0, \"byteOffset\": %zu, \"byteLength\": %zu}",
             g->view_count ? ", " : "", g->size, bytes);
    snprintf(g->accessors + al, sizeof g->accessors - al,
             "%s{\"bufferView\": %d, \"componentType\": %d, \"type\": \"%s\", \"count\": %d%s%s}",
             g->accessor_count ? ", " : "", g->view_count, ctype, type, count, extra ? ", " : "",
             extra ? extra : "");
    g->size += bytes;
    g->view_count++;
    return g->accessor_count++;
}

static void gb_base64(const unsigned char *d, size_t n, FILE *f)
{
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)d[i] << 16 | (i + 1 < n ? (unsigned)d[i + 1] << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        fputc(t[v >> 18 & 63], f);
        fputc(t[v >> 12 & 63], f);
        fputc(i + 1 < n ? t[v >> 6 & 63] : '=', f);
        fputc(i + 2 < n ? t[v & 63] : '=', f);
    }
}

/* Writes path. buffer_uri NULL embeds the buffer as a data URI; otherwise it
 * is the URI written (the file itself is not created). */
static bool gb_write(const gltf_builder *g, const char *path, const char *rest, const char *buffer_uri)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return false;
    fprintf(f, "{\"asset\": {\"version\": \"2.0\"},\n\"buffers\": [{\"byteLength\": %zu, \"uri\": \"", g->size);
    if (buffer_uri)
        fputs(buffer_uri, f);
    else {
        fputs("data:application/octet-stream;base64,", f);
        gb_base64(g->bin, g->size, f);
    }
    fprintf(f, "\"}],\n\"bufferViews\": [%s],\n\"accessors\": [%s]%s%s}\n", g->views, g->accessors,
            rest && *rest ? ",\n" : "", rest ? rest : "");
    return fclose(f) == 0;
}

#endif
