/* libFuzzer target for the glTF adapter (tinygltf plus our validation): any
 * input must load or fail with a message, never crash, leak or trip UBSan.
 * The name points into a directory that does not exist, so external URIs
 * fail instead of reading whatever lies beside the fuzzer. */
#include <stddef.h>
#include <stdint.h>

#include "scene/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int quiet;
    if (!quiet++)
        prt_set_quiet(true);
    prt_scene s;
    prt_error err;
    if (prt_scene_load_gltf_memory(data, size, "/nonexistent-prt-fuzz/input.gltf", &s, &err))
        prt_scene_free(&s);
    return 0;
}
