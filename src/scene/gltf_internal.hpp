/* What the tinygltf adapter's files share (gltf_accessors.cpp, gltf_read.cpp,
 * gltf_write.cpp): the error contract and the accessor reader. Internal to
 * src/scene; the rest of prt sees only the C interface of scene.h.
 *
 * Errors are thrown as load_error (fail) and caught at the extern "C"
 * entry points, which turn them into a one-line prt_error. */
#ifndef PRT_SCENE_GLTF_INTERNAL_HPP
#define PRT_SCENE_GLTF_INTERNAL_HPP

#include <tiny_gltf.h>

#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <vector>

extern "C" {
#include "scene/scene.h"
}

namespace prt_gltf {

struct load_error {
    std::string message;
};

[[noreturn]] inline void fail(const char *fmt, ...) PRT_PRINTF(1, 2);
inline void fail(const char *fmt, ...)
{
    char buf[PRT_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw load_error{buf};
}

/* tinygltf's messages are multi-line; the contract is one line. */
inline std::string one_line(const std::string &s)
{
    std::string out;
    for (char c : s) {
        if (c == '\n' || c == '\r') {
            if (!out.empty() && out.back() != ' ')
                out += "; ";
        } else
            out += c;
    }
    while (!out.empty() && (out.back() == ' ' || out.back() == ';'))
        out.pop_back();
    return out;
}

/* Checked reads of a model's accessors (gltf_accessors.cpp). `path` names
 * the file in error messages; `what` names the attribute being read. */
struct accessor_reader {
    const char *path;
    const tinygltf::Model &model;

    accessor_reader(const char *p, const tinygltf::Model &m) : path(p), model(m) {}

    /* Accessor `index` as comps doubles per element; see the definition. */
    std::vector<double> read_accessor(int index, const char *what, std::initializer_list<int> allowed,
                                      int *comps_out, size_t *count_out, bool integer_only = false,
                                      bool finite_only = true);
    const unsigned char *view_range(int view, size_t byte_offset, size_t count, size_t elem, const char *what,
                                    int acc, size_t *stride_out);
    void read_view(int view, size_t byte_offset, size_t count, size_t elem, int csize, int comps, int ctype,
                   bool normalized, double *out, std::vector<uint32_t> *idx_out, const char *what, int acc);
    void apply_sparse(const tinygltf::Accessor &a, int index, size_t elem, int csize, int comps,
                      std::vector<double> &out, const char *what);
    /* A scalar unsigned index accessor. */
    std::vector<uint32_t> read_indices(int index, const char *what);
};

} // namespace prt_gltf

#endif
