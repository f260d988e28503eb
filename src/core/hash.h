/* A 64-bit integer mixer for the open-addressing hash tables (the
 * refinement's edge and point maps, the smooth subdivision's position-keyed
 * edges): MurmurHash3's finaliser, every input bit affects every output bit,
 * so table slots come from its low bits. */
#ifndef PRT_CORE_HASH_H
#define PRT_CORE_HASH_H

#include <stdint.h>

static inline uint64_t prt_hash_mix64(uint64_t k)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ull;
    k ^= k >> 33;
    return k;
}

#endif
