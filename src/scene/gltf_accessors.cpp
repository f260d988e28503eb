/* glTF accessors and buffer views: validation and reading.
 *
 * tinygltf resolves buffers but checks little else, so every accessor,
 * buffer view and buffer index and every byte range (strides, offsets,
 * sparse substitutions) is checked here, with overflow-safe arithmetic,
 * before anything is read or allocated: a malformed file is a one-line
 * error, never a crash or a giant allocation. gltf_read.cpp reads mesh
 * attributes and indices only through accessor_reader. */
#include "scene/gltf_internal.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <vector>

namespace {

bool add_overflows(size_t a, size_t b, size_t *out) { return __builtin_add_overflow(a, b, out); }
bool mul_overflows(size_t a, size_t b, size_t *out) { return __builtin_mul_overflow(a, b, out); }

int component_size(int type)
{
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
    }
}

int type_components(int type)
{
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0; /* matrices: never a mesh attribute we read */
    }
}

/* One component as a double, with glTF's normalisation rules. */
double read_component(const unsigned char *p, int ctype, bool normalized)
{
    switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; memcpy(&f, p, 4); return f; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        double v = (int8_t)p[0];
        return normalized ? std::fmax(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t u; memcpy(&u, p, 2);
        return normalized ? u / 65535.0 : u;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t s; memcpy(&s, p, 2);
        return normalized ? std::fmax(s / 32767.0, -1.0) : s;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t u; memcpy(&u, p, 4); return u; }
    case TINYGLTF_COMPONENT_TYPE_INT: { int32_t i; memcpy(&i, p, 4); return i; }
    }
    return 0;
}

} // namespace

namespace prt_gltf {

/* Reads accessor `index` as `comps` doubles per element (count elements).
 * `allowed` lists acceptable component counts, e.g. {3} or {3, 4}. */
std::vector<double> accessor_reader::read_accessor(int index, const char *what, std::initializer_list<int> allowed,
                                                   int *comps_out, size_t *count_out, bool integer_only,
                                                   bool finite_only)
{
    if (index < 0 || (size_t)index >= model.accessors.size())
        fail("%s: %s: accessor %d does not exist", path, what, index);
    const tinygltf::Accessor &a = model.accessors[index];
    int csize = component_size(a.componentType);
    int comps = type_components(a.type);
    if (!csize)
        fail("%s: %s: accessor %d has bad componentType %d", path, what, index, a.componentType);
    bool ok = false;
    for (int c : allowed)
        ok |= c == comps;
    if (!ok)
        fail("%s: %s: accessor %d has unsupported type %d", path, what, index, a.type);
    if (integer_only && (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT || a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                         a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT || a.componentType == TINYGLTF_COMPONENT_TYPE_INT))
        fail("%s: %s: accessor %d must be unsigned byte, short or int", path, what, index);
    if (a.count > 0xffffffffu)
        fail("%s: %s: accessor %d count %zu is too large", path, what, index, a.count);
    size_t count = a.count, elem = (size_t)csize * comps;
    size_t total;
    if (mul_overflows(count, (size_t)comps, &total))
        fail("%s: %s: accessor %d is too large", path, what, index);
    size_t stride;
    if (a.bufferView >= 0)
        view_range(a.bufferView, a.byteOffset, count, elem, what, index, &stride);
    else if (count > (1u << 24))
        fail("%s: %s: accessor %d has %zu elements and no buffer view", path, what, index, count);
    std::vector<double> out(total, 0.0);
    if (a.bufferView >= 0)
        read_view(a.bufferView, a.byteOffset, count, elem, csize, comps, a.componentType, a.normalized,
                  out.data(), nullptr, what, index);
    if (a.sparse.isSparse)
        apply_sparse(a, index, elem, csize, comps, out, what);
    if (finite_only)
        for (double v : out)
            if (!std::isfinite(v))
                fail("%s: %s: accessor %d holds NaN or infinite values", path, what, index);
    *comps_out = comps;
    *count_out = count;
    return out;
}

/* Checks that count elements of elem bytes at byte_offset fit in buffer
 * view `view` and its buffer; returns the first element and the stride.
 * Called before anything is allocated for the elements, so a huge count
 * is an error, not an allocation. */
const unsigned char *accessor_reader::view_range(int view, size_t byte_offset, size_t count, size_t elem,
                                                 const char *what, int acc, size_t *stride_out)
{
    if (view < 0 || (size_t)view >= model.bufferViews.size())
        fail("%s: %s: accessor %d: buffer view %d does not exist", path, what, acc, view);
    const tinygltf::BufferView &bv = model.bufferViews[view];
    if (bv.buffer < 0 || (size_t)bv.buffer >= model.buffers.size())
        fail("%s: %s: buffer view %d: buffer %d does not exist", path, what, view, bv.buffer);
    const std::vector<unsigned char> &data = model.buffers[bv.buffer].data;
    size_t view_end;
    if (add_overflows(bv.byteOffset, bv.byteLength, &view_end) || view_end > data.size())
        fail("%s: %s: buffer view %d (bytes %zu + %zu) lies outside buffer %d (%zu bytes)", path, what,
             view, bv.byteOffset, bv.byteLength, bv.buffer, data.size());
    size_t stride = bv.byteStride ? bv.byteStride : elem;
    if (stride < elem)
        fail("%s: %s: buffer view %d: byteStride %zu is smaller than an element (%zu bytes)", path, what,
             view, stride, elem);
    *stride_out = stride;
    size_t start, span, end;
    if (add_overflows(bv.byteOffset, byte_offset, &start) || start > view_end)
        fail("%s: %s: accessor %d starts outside its buffer view %d", path, what, acc, view);
    if (count == 0)
        return data.data() + start;
    if (mul_overflows(count - 1, stride, &span) || add_overflows(start, span, &end) ||
        add_overflows(end, elem, &end) || end > view_end)
        fail("%s: %s: accessor %d (%zu elements) lies outside its buffer view %d (%zu bytes)", path, what,
             acc, count, view, bv.byteLength);
    return data.data() + start;
}

/* Reads count elements from a buffer view into out (comps doubles each),
 * or, with idx_out, integer indices. */
void accessor_reader::read_view(int view, size_t byte_offset, size_t count, size_t elem, int csize, int comps,
                                int ctype, bool normalized, double *out, std::vector<uint32_t> *idx_out,
                                const char *what, int acc)
{
    size_t stride;
    const unsigned char *base = view_range(view, byte_offset, count, elem, what, acc, &stride);
    for (size_t i = 0; i < count; i++) {
        const unsigned char *p = base + i * stride;
        if (idx_out)
            (*idx_out)[i] = (uint32_t)read_component(p, ctype, false);
        else
            for (int c = 0; c < comps; c++)
                out[i * comps + c] = read_component(p + (size_t)c * csize, ctype, normalized);
    }
}

void accessor_reader::apply_sparse(const tinygltf::Accessor &a, int index, size_t elem, int csize, int comps,
                                   std::vector<double> &out, const char *what)
{
    if (a.sparse.count < 0 || (size_t)a.sparse.count > a.count)
        fail("%s: %s: accessor %d: bad sparse count %d", path, what, index, a.sparse.count);
    size_t n = (size_t)a.sparse.count;
    int ictype = a.sparse.indices.componentType;
    if (ictype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ictype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        ictype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail("%s: %s: accessor %d: bad sparse index type %d", path, what, index, ictype);
    if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
        fail("%s: %s: accessor %d: negative sparse byteOffset", path, what, index);
    size_t stride;
    view_range(a.sparse.indices.bufferView, (size_t)a.sparse.indices.byteOffset, n,
               (size_t)component_size(ictype), what, index, &stride);
    view_range(a.sparse.values.bufferView, (size_t)a.sparse.values.byteOffset, n, elem, what, index, &stride);
    std::vector<uint32_t> sidx(n);
    read_view(a.sparse.indices.bufferView, (size_t)a.sparse.indices.byteOffset, n, (size_t)component_size(ictype),
              component_size(ictype), 1, ictype, false, nullptr, &sidx, what, index);
    std::vector<double> vals(n * comps);
    read_view(a.sparse.values.bufferView, (size_t)a.sparse.values.byteOffset, n, elem, csize, comps,
              a.componentType, a.normalized, vals.data(), nullptr, what, index);
    for (size_t k = 0; k < n; k++) {
        if (sidx[k] >= a.count)
            fail("%s: %s: accessor %d: sparse index %u out of range (count %zu)", path, what, index, sidx[k],
                 a.count);
        for (int c = 0; c < comps; c++)
            out[(size_t)sidx[k] * comps + c] = vals[k * comps + c];
    }
}

std::vector<uint32_t> accessor_reader::read_indices(int index, const char *what)
{
    if (index < 0 || (size_t)index >= model.accessors.size())
        fail("%s: %s: accessor %d does not exist", path, what, index);
    const tinygltf::Accessor &a = model.accessors[index];
    if (a.type != TINYGLTF_TYPE_SCALAR ||
        (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
         a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
         a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
        fail("%s: %s: accessor %d must be scalar unsigned byte, short or int", path, what, index);
    if (a.sparse.isSparse) {
        /* Rare for indices: go through the general reader (exact for u32 in a double). */
        int comps;
        size_t count;
        std::vector<double> d = read_accessor(index, what, {1}, &comps, &count, true);
        return std::vector<uint32_t>(d.begin(), d.end());
    }
    if (a.count > 0xffffffffu)
        fail("%s: %s: accessor %d count %zu is too large", path, what, index, a.count);
    int cs = component_size(a.componentType);
    size_t stride;
    if (a.bufferView >= 0)
        view_range(a.bufferView, a.byteOffset, a.count, (size_t)cs, what, index, &stride);
    else if (a.count > (1u << 24))
        fail("%s: %s: accessor %d has %zu elements and no buffer view", path, what, index, a.count);
    std::vector<uint32_t> out(a.count, 0);
    if (a.bufferView >= 0) {
        read_view(a.bufferView, a.byteOffset, a.count, (size_t)cs, cs, 1, a.componentType, false, nullptr, &out,
                  what, index);
    }
    return out;
}

} // namespace prt_gltf
