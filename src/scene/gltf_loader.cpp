/* The tinygltf adapter: the only C++ in src/scene, exposing scene.h.
 *
 * Debian's libtinygltf-dev ships tinygltf 2.7 as a prebuilt shared library
 * (nlohmann json, stb_image and stb_image_write compiled in, linked against
 * libstb), so this file includes tiny_gltf.h for the declarations only and
 * never defines TINYGLTF_IMPLEMENTATION. Image decoding (PNG, JPEG) is the
 * library's default stb loader, behind a size check (stbi_info_from_memory,
 * from Debian's libstb, which tinygltf links anyway) so that a small file
 * declaring a huge image is an error rather than a giant allocation.
 *
 * tinygltf parses JSON and resolves buffers but checks little else: every
 * index (node, mesh, accessor, buffer view, material, texture, image) and
 * every accessor's byte range is checked here before use, with overflow-safe
 * arithmetic, so a malformed file is a one-line error and never a crash. */
#include <stb_image.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "core/fileio.h"
#include "scene/scene.h"
}

namespace {

/* Far beyond what a bake can handle; a bound on memory for hostile files
 * (a node DAG can instance a mesh exponentially often). */
#define PRT_MAX_SCENE_VERTICES (1u << 26)

struct load_error {
    std::string message;
};

[[noreturn]] void fail(const char *fmt, ...) PRT_PRINTF(1, 2);
void fail(const char *fmt, ...)
{
    char buf[PRT_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw load_error{buf};
}

/* tinygltf's messages are multi-line; the contract is one line. */
std::string one_line(const std::string &s)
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

struct loader {
    const char *path;
    const tinygltf::Model &model;
    prt_scene *scene;

    std::vector<float> pos, nrm, uv, col;
    std::vector<uint32_t> idx, vmat;
    bool want_uvs = false, any_colors = false;
    std::vector<int> mat_texcoord;     /* per prt material: TEXCOORD set of its texture */
    int default_material = -1;         /* prt index of the appended glTF default material */
    bool warned_mode = false, warned_no_position = false;
    std::vector<int> node_stack;
    size_t node_visits = 0;

    loader(const char *p, const tinygltf::Model &m, prt_scene *s) : path(p), model(m), scene(s) {}

    /* Reads accessor `index` as `comps` doubles per element (count elements).
     * `allowed` lists acceptable component counts, e.g. {3} or {3, 4}. */
    std::vector<double> read_accessor(int index, const char *what, std::initializer_list<int> allowed,
                                      int *comps_out, size_t *count_out, bool integer_only = false,
                                      bool finite_only = true)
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
    const unsigned char *view_range(int view, size_t byte_offset, size_t count, size_t elem, const char *what,
                                    int acc, size_t *stride_out)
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
    void read_view(int view, size_t byte_offset, size_t count, size_t elem, int csize, int comps, int ctype,
                   bool normalized, double *out, std::vector<uint32_t> *idx_out, const char *what, int acc)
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

    void apply_sparse(const tinygltf::Accessor &a, int index, size_t elem, int csize, int comps,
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

    std::vector<uint32_t> read_indices(int index, const char *what)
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

    int attribute(const tinygltf::Primitive &prim, const std::string &name)
    {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
    }

    void add_primitive(int mesh_index, int prim_index, const tinygltf::Primitive &prim, const double m[16],
                       const double nm[9], bool mirrored)
    {
        char what[128];
        int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            mode != TINYGLTF_MODE_TRIANGLE_FAN) {
            if (mode < 0 || mode > TINYGLTF_MODE_TRIANGLE_FAN)
                fail("%s: mesh %d primitive %d: bad mode %d", path, mesh_index, prim_index, mode);
            if (!warned_mode)
                prt_warn("%s: mesh %d primitive %d: points and lines are skipped", path, mesh_index, prim_index);
            warned_mode = true;
            return;
        }
        int pos_acc = attribute(prim, "POSITION");
        if (pos_acc < 0) {
            if (!warned_no_position)
                prt_warn("%s: mesh %d primitive %d has no POSITION; skipped", path, mesh_index, prim_index);
            warned_no_position = true;
            return;
        }
        snprintf(what, sizeof what, "mesh %d primitive %d POSITION", mesh_index, prim_index);
        int comps;
        size_t nv;
        std::vector<double> p = read_accessor(pos_acc, what, {3}, &comps, &nv);

        /* Triangle list in local vertex numbering. */
        std::vector<uint32_t> src;
        if (prim.indices >= 0) {
            snprintf(what, sizeof what, "mesh %d primitive %d indices", mesh_index, prim_index);
            src = read_indices(prim.indices, what);
            for (size_t i = 0; i < src.size(); i++)
                if (src[i] >= nv)
                    fail("%s: mesh %d primitive %d: index %u out of range (%zu vertices)", path, mesh_index,
                         prim_index, src[i], nv);
        } else {
            src.resize(nv);
            for (size_t i = 0; i < nv; i++)
                src[i] = (uint32_t)i;
        }
        std::vector<uint32_t> tri;
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            tri.assign(src.begin(), src.end() - src.size() % 3);
        } else if (src.size() >= 3) {
            for (size_t i = 0; i + 2 < src.size(); i++) {
                uint32_t a, b, c;
                if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                    /* Every other triangle of a strip is wound the other way. */
                    a = src[i + (i & 1)], b = src[i + 1 - (i & 1)], c = src[i + 2];
                } else {
                    a = src[0], b = src[i + 1], c = src[i + 2];
                }
                tri.push_back(a), tri.push_back(b), tri.push_back(c);
            }
        }
        if (tri.empty())
            return;

        size_t base = pos.size() / 3;
        if (base + nv > PRT_MAX_SCENE_VERTICES || (idx.size() + tri.size()) / 3 > PRT_MAX_SCENE_VERTICES)
            fail("%s: the scene has more than %u vertices or triangles (node instancing?)", path,
                 PRT_MAX_SCENE_VERTICES);

        /* Positions to world space. */
        for (size_t v = 0; v < nv; v++) {
            const double *x = &p[3 * v];
            for (int r = 0; r < 3; r++) {
                double w = m[r] * x[0] + m[4 + r] * x[1] + m[8 + r] * x[2] + m[12 + r];
                if (!std::isfinite(w) || std::fabs(w) > 3e38)
                    fail("%s: mesh %d primitive %d: NaN or infinite positions after the node transform", path,
                         mesh_index, prim_index);
                pos.push_back((float)w);
            }
        }
        for (size_t t = 0; t < tri.size(); t += 3) {
            /* A mirroring transform turns counter-clockwise faces clockwise. */
            idx.push_back((uint32_t)(base + tri[t]));
            idx.push_back((uint32_t)(base + tri[t + (mirrored ? 2 : 1)]));
            idx.push_back((uint32_t)(base + tri[t + (mirrored ? 1 : 2)]));
        }
        const float *wpos = pos.data() + 3 * base;
        std::vector<uint32_t> local(tri.size());
        for (size_t t = 0; t < tri.size(); t++)
            local[t] = idx[idx.size() - tri.size() + t] - (uint32_t)base;

        /* Normals: transformed by the inverse transpose, or generated. */
        int nrm_acc = attribute(prim, "NORMAL");
        std::vector<float> n(3 * nv);
        if (nrm_acc >= 0) {
            snprintf(what, sizeof what, "mesh %d primitive %d NORMAL", mesh_index, prim_index);
            size_t cnt;
            /* NaN normals are repaired below, not an error. */
            std::vector<double> nn = read_accessor(nrm_acc, what, {3}, &comps, &cnt, false, false);
            if (cnt != nv)
                fail("%s: %s has %zu elements, POSITION has %zu", path, what, cnt, nv);
            for (size_t v = 0; v < nv; v++)
                for (int r = 0; r < 3; r++)
                    n[3 * v + r] = (float)(nm[r] * nn[3 * v] + nm[3 + r] * nn[3 * v + 1] + nm[6 + r] * nn[3 * v + 2]);
            uint32_t bad = prt_mesh_repair_normals(wpos, (uint32_t)nv, local.data(), (uint32_t)(local.size() / 3),
                                                   n.data());
            if (bad)
                prt_warn("%s: mesh %d primitive %d: %u zero-length or NaN normals replaced by generated ones", path,
                         mesh_index, prim_index, bad);
        } else {
            prt_mesh_generate_normals(wpos, (uint32_t)nv, local.data(), (uint32_t)(local.size() / 3), n.data());
            /* Unreferenced or degenerate-only vertices get +Y, silently. */
            prt_mesh_repair_normals(wpos, (uint32_t)nv, local.data(), (uint32_t)(local.size() / 3), n.data());
        }
        nrm.insert(nrm.end(), n.begin(), n.end());

        /* Material. */
        uint32_t mat;
        if (prim.material >= 0) {
            if ((size_t)prim.material >= model.materials.size())
                fail("%s: mesh %d primitive %d: material %d does not exist", path, mesh_index, prim_index,
                     prim.material);
            mat = (uint32_t)prim.material;
        } else {
            if (default_material < 0)
                default_material = (int)model.materials.size();
            mat = (uint32_t)default_material;
        }
        vmat.insert(vmat.end(), nv, mat);

        /* UVs of the set the material's texture samples. */
        int set = mat < mat_texcoord.size() ? mat_texcoord[mat] : -1;
        std::vector<float> t(2 * nv, 0.0f);
        if (set >= 0) {
            int uv_acc = attribute(prim, "TEXCOORD_" + std::to_string(set));
            if (uv_acc >= 0) {
                snprintf(what, sizeof what, "mesh %d primitive %d TEXCOORD_%d", mesh_index, prim_index, set);
                size_t cnt;
                std::vector<double> tt = read_accessor(uv_acc, what, {2}, &comps, &cnt);
                if (cnt != nv)
                    fail("%s: %s has %zu elements, POSITION has %zu", path, what, cnt, nv);
                for (size_t k = 0; k < 2 * nv; k++)
                    t[k] = (float)tt[k];
            } else
                prt_warn("%s: mesh %d primitive %d: textured material but no TEXCOORD_%d", path, mesh_index,
                         prim_index, set);
        }
        uv.insert(uv.end(), t.begin(), t.end());

        /* Vertex colours (linear, RGB or RGBA). */
        int col_acc = attribute(prim, "COLOR_0");
        std::vector<float> c(4 * nv, 1.0f);
        if (col_acc >= 0) {
            snprintf(what, sizeof what, "mesh %d primitive %d COLOR_0", mesh_index, prim_index);
            size_t cnt;
            std::vector<double> cc = read_accessor(col_acc, what, {3, 4}, &comps, &cnt);
            if (cnt != nv)
                fail("%s: %s has %zu elements, POSITION has %zu", path, what, cnt, nv);
            for (size_t v = 0; v < nv; v++)
                for (int k = 0; k < comps; k++)
                    c[4 * v + k] = (float)cc[v * comps + k];
            any_colors = true;
        }
        col.insert(col.end(), c.begin(), c.end());
    }

    static void node_matrix(const tinygltf::Node &node, double out[16])
    {
        if (node.matrix.size() == 16) {
            for (int k = 0; k < 16; k++)
                out[k] = node.matrix[k];
            return;
        }
        double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
        if (node.translation.size() == 3)
            for (int k = 0; k < 3; k++)
                t[k] = node.translation[k];
        if (node.rotation.size() == 4)
            for (int k = 0; k < 4; k++)
                q[k] = node.rotation[k];
        if (node.scale.size() == 3)
            for (int k = 0; k < 3; k++)
                s[k] = node.scale[k];
        double ql = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (ql > 0)
            for (double &x : q)
                x /= ql;
        double x = q[0], y = q[1], z = q[2], w = q[3];
        double r[9] = {/* column-major */
                       1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
        for (int c = 0; c < 3; c++)
            for (int rr = 0; rr < 3; rr++)
                out[4 * c + rr] = r[3 * c + rr] * s[c];
        out[3] = out[7] = out[11] = 0;
        out[12] = t[0], out[13] = t[1], out[14] = t[2], out[15] = 1;
    }

    static void mat_mul(const double a[16], const double b[16], double out[16])
    {
        for (int c = 0; c < 4; c++)
            for (int r = 0; r < 4; r++) {
                double s = 0;
                for (int k = 0; k < 4; k++)
                    s += a[4 * k + r] * b[4 * c + k];
                out[4 * c + r] = s;
            }
    }

    void visit(int node_index, const double parent[16])
    {
        if (node_index < 0 || (size_t)node_index >= model.nodes.size())
            fail("%s: node %d does not exist", path, node_index);
        for (int n : node_stack)
            if (n == node_index)
                fail("%s: node %d is its own ancestor (cycle in the node hierarchy)", path, node_index);
        if (node_stack.size() > 256)
            fail("%s: node hierarchy deeper than 256", path);
        if (++node_visits > (1u << 22))
            fail("%s: the node hierarchy instantiates more than 4M nodes", path);
        const tinygltf::Node &node = model.nodes[node_index];
        if (!node.matrix.empty() && node.matrix.size() != 16)
            fail("%s: node %d: matrix must have 16 numbers", path, node_index);
        if ((!node.translation.empty() && node.translation.size() != 3) ||
            (!node.rotation.empty() && node.rotation.size() != 4) || (!node.scale.empty() && node.scale.size() != 3))
            fail("%s: node %d: bad translation, rotation or scale", path, node_index);
        double local[16], world[16];
        node_matrix(node, local);
        mat_mul(parent, local, world);
        for (double v : world)
            if (!std::isfinite(v))
                fail("%s: node %d: NaN or infinite transform", path, node_index);
        node_stack.push_back(node_index);
        if (node.mesh >= 0) {
            if ((size_t)node.mesh >= model.meshes.size())
                fail("%s: node %d: mesh %d does not exist", path, node_index, node.mesh);
            /* Normal matrix: inverse transpose of the upper 3x3 (column-major). */
            const double *w = world;
            double a = w[0], b = w[4], c = w[8], d = w[1], e = w[5], f = w[9], g = w[2], h = w[6], i = w[10];
            double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
            if (!(std::fabs(det) > 1e-30)) {
                prt_warn("%s: node %d has a singular transform; its mesh is skipped", path, node_index);
            } else {
                /* cofactor matrix / det = inverse transpose; stored column-major as nm[3 * col + row]. */
                double nm[9] = {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
                                (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
                                (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
                /* nm as written is the inverse in row-major = inverse transpose in column-major. */
                const tinygltf::Mesh &mesh = model.meshes[node.mesh];
                for (size_t k = 0; k < mesh.primitives.size(); k++)
                    add_primitive(node.mesh, (int)k, mesh.primitives[k], world, nm, det < 0);
            }
        }
        for (int child : node.children)
            visit(child, world);
        node_stack.pop_back();
    }

    std::vector<int> root_nodes()
    {
        if (!model.scenes.empty()) {
            int s = model.defaultScene;
            if (s < 0)
                s = 0;
            if ((size_t)s >= model.scenes.size())
                fail("%s: default scene %d does not exist", path, s);
            return model.scenes[s].nodes;
        }
        std::vector<char> is_child(model.nodes.size(), 0);
        for (const tinygltf::Node &n : model.nodes)
            for (int c : n.children)
                if (c >= 0 && (size_t)c < is_child.size())
                    is_child[c] = 1;
        std::vector<int> roots;
        for (size_t k = 0; k < model.nodes.size(); k++)
            if (!is_child[k])
                roots.push_back((int)k);
        return roots;
    }

    static float srgb_to_linear(float c)
    {
        return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
    }

    /* Materials (and the base-colour textures they use) into the C scene. */
    void load_materials(std::vector<prt_material> &mats, std::vector<prt_texture> &texs)
    {
        std::vector<int> image_to_texture(model.images.size(), -1);
        for (size_t k = 0; k < model.materials.size(); k++) {
            const tinygltf::Material &gm = model.materials[k];
            prt_material pm;
            memset(&pm, 0, sizeof pm);
            snprintf(pm.name, sizeof pm.name, "%s", gm.name.empty() ? ("material " + std::to_string(k)).c_str()
                                                                    : gm.name.c_str());
            const tinygltf::PbrMetallicRoughness &pbr = gm.pbrMetallicRoughness;
            for (int c = 0; c < 4; c++) {
                double v = pbr.baseColorFactor.size() == 4 ? pbr.baseColorFactor[c] : 1.0;
                pm.base_color[c] = (float)(std::isfinite(v) ? std::fmin(std::fmax(v, 0.0), 1.0) : 1.0);
            }
            auto clamp01 = [](double v, double def) {
                return (float)(std::isfinite(v) ? std::fmin(std::fmax(v, 0.0), 1.0) : def);
            };
            pm.metallic = clamp01(pbr.metallicFactor, 1.0);
            pm.roughness = clamp01(pbr.roughnessFactor, 1.0);
            pm.specular = 1.0f;
            auto ext = gm.extensions.find("KHR_materials_specular");
            if (ext != gm.extensions.end() && ext->second.IsObject() && ext->second.Has("specularFactor") &&
                ext->second.Get("specularFactor").IsNumber())
                pm.specular = clamp01(ext->second.Get("specularFactor").GetNumberAsDouble(), 1.0);
            pm.double_sided = gm.doubleSided ? 1 : 0;
            pm.texture = -1;
            int texcoord = -1;
            int ti = pbr.baseColorTexture.index;
            if (ti >= 0) {
                if ((size_t)ti >= model.textures.size())
                    fail("%s: material %zu: texture %d does not exist", path, k, ti);
                int src = model.textures[ti].source;
                if (src < 0 || (size_t)src >= model.images.size())
                    fail("%s: texture %d: image %d does not exist", path, ti, src);
                if (image_to_texture[src] < 0)
                    image_to_texture[src] = add_texture(model.images[src], src, texs);
                pm.texture = image_to_texture[src];
                if (pm.texture >= 0) {
                    texcoord = pbr.baseColorTexture.texCoord;
                    if (texcoord < 0)
                        fail("%s: material %zu: bad texCoord %d", path, k, texcoord);
                }
            }
            prt_material_derive(&pm);
            mats.push_back(pm);
            mat_texcoord.push_back(texcoord);
        }
    }

    int add_texture(const tinygltf::Image &img, int index, std::vector<prt_texture> &texs)
    {
        if (img.image.empty() || img.width <= 0 || img.height <= 0 || img.component < 1 || img.component > 4 ||
            (img.bits != 8 && img.bits != 16)) {
            prt_warn("%s: image %d could not be decoded; its material is drawn untextured", path, index);
            return -1;
        }
        size_t w = (size_t)img.width, h = (size_t)img.height, bpc = (size_t)img.bits / 8, n = w * h;
        if (img.image.size() < n * img.component * bpc)
            fail("%s: image %d: decoded data too short", path, index);
        prt_texture t;
        memset(&t, 0, sizeof t);
        t.width = img.width;
        t.height = img.height;
        t.rgba = (uint8_t *)malloc(n * 4);
        if (!t.rgba)
            throw std::bad_alloc();
        double sum[3] = {0, 0, 0};
        float lut[256];
        for (int k = 0; k < 256; k++)
            lut[k] = srgb_to_linear(k / 255.0f);
        for (size_t p = 0; p < n; p++) {
            uint8_t px[4] = {0, 0, 0, 255};
            for (int c = 0; c < img.component; c++) {
                const unsigned char *s = &img.image[(p * img.component + c) * bpc];
                /* 16-bit: round to the nearest 8-bit value (little-endian host). */
                px[c] = bpc == 1 ? s[0] : (uint8_t)(((unsigned)(s[0] | s[1] << 8) * 255u + 32767u) / 65535u);
            }
            if (img.component == 1 || img.component == 2) { /* grey (+ alpha) */
                px[3] = img.component == 2 ? px[1] : 255;
                px[1] = px[2] = px[0];
            }
            memcpy(t.rgba + 4 * p, px, 4);
            for (int c = 0; c < 3; c++)
                sum[c] += lut[px[c]];
        }
        for (int c = 0; c < 3; c++)
            t.average[c] = (float)(sum[c] / (double)n);
        texs.push_back(t);
        return (int)texs.size() - 1;
    }

    template <typename T> static T *copy_out(const std::vector<T> &v)
    {
        T *p = (T *)malloc(v.size() * sizeof(T) + 1);
        if (!p)
            throw std::bad_alloc();
        if (!v.empty())
            memcpy(p, v.data(), v.size() * sizeof(T));
        return p;
    }

    void run()
    {
        std::vector<prt_material> mats;
        std::vector<prt_texture> texs;
        struct texture_guard {
            std::vector<prt_texture> &t;
            ~texture_guard()
            {
                for (prt_texture &x : t)
                    free(x.rgba);
            }
        } guard{texs};
        load_materials(mats, texs);
        want_uvs = !texs.empty();

        static const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        for (int root : root_nodes())
            visit(root, identity);
        if (idx.empty())
            fail("%s: no triangles in the default scene", path);

        if (default_material >= 0) {
            /* glTF's default material: baseColor 1, metallic 1, roughness 1. */
            prt_material pm;
            memset(&pm, 0, sizeof pm);
            snprintf(pm.name, sizeof pm.name, "default");
            for (float &c : pm.base_color)
                c = 1.0f;
            pm.metallic = 1.0f;
            pm.roughness = 1.0f;
            pm.specular = 1.0f;
            pm.texture = -1;
            prt_material_derive(&pm);
            mats.push_back(pm);
        }

        prt_scene &s = *scene;
        s.vertex_count = (uint32_t)(pos.size() / 3);
        s.triangle_count = (uint32_t)(idx.size() / 3);
        s.positions = copy_out(pos);
        s.normals = copy_out(nrm);
        if (want_uvs)
            s.uvs = copy_out(uv);
        if (any_colors)
            s.colors = copy_out(col);
        s.indices = copy_out(idx);
        s.vertex_material = copy_out(vmat);
        s.material_count = (uint32_t)mats.size();
        s.materials = copy_out(mats);
        s.texture_count = (uint32_t)texs.size();
        s.textures = copy_out(texs);
        texs.clear(); /* ownership moved to the scene */
        prt_scene_update_bounds(&s);
    }
};

/* Images larger than this are refused before decoding (64 Mpixel, 256 MiB as RGBA8). */
#define PRT_MAX_IMAGE_PIXELS (1u << 26)

bool checked_image_loader(tinygltf::Image *image, const int index, std::string *err, std::string *warn, int req_w,
                          int req_h, const unsigned char *bytes, int size, void *user)
{
    int w = 0, h = 0, comp = 0;
    if (stbi_info_from_memory(bytes, size, &w, &h, &comp) &&
        (w <= 0 || h <= 0 || (uint64_t)w * (uint64_t)h > PRT_MAX_IMAGE_PIXELS)) {
        if (err)
            *err += "image " + std::to_string(index) + " is " + std::to_string(w) + "x" + std::to_string(h) +
                    ", larger than prt accepts (64 Mpixel)";
        return false;
    }
    return tinygltf::LoadImageData(image, index, err, warn, req_w, req_h, bytes, size, user);
}

std::string dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? std::string(path, (size_t)(slash - path + 1)) : std::string("./");
}

/* A .glb's header and chunk table, checked before tinygltf sees it so that a
 * truncated file says so. */
void check_glb(const unsigned char *d, size_t size, const char *name)
{
    auto u32 = [&](size_t off) { uint32_t v; memcpy(&v, d + off, 4); return v; };
    if (size < 20)
        fail("%s: truncated .glb (%zu bytes, header needs 20)", name, size);
    if (u32(4) != 2)
        fail("%s: unsupported .glb version %u (need 2)", name, u32(4));
    if (u32(8) > size)
        fail("%s: truncated .glb (header says %u bytes, file has %zu)", name, u32(8), size);
    if (u32(16) != 0x4E4F534Au)
        fail("%s: .glb: first chunk is not JSON", name);
    if ((size_t)u32(12) > size - 20)
        fail("%s: truncated .glb (JSON chunk of %u bytes, file has %zu)", name, u32(12), size);
}

} // namespace

extern "C" bool prt_scene_load_gltf_memory(const void *data, size_t size, const char *name, prt_scene *scene,
                                           prt_error *err)
{
    memset(scene, 0, sizeof *scene);
    try {
        const unsigned char *d = (const unsigned char *)data;
        if (size > 0xffffffffu)
            fail("%s: larger than 4 GiB", name);
        bool glb = size >= 4 && memcmp(d, "glTF", 4) == 0;
        if (glb)
            check_glb(d, size, name);
        tinygltf::TinyGLTF gltf;
        gltf.SetImageLoader(checked_image_loader, nullptr);
        tinygltf::Model model;
        std::string terr, twarn;
        bool ok = glb ? gltf.LoadBinaryFromMemory(&model, &terr, &twarn, d, (unsigned)size, dir_of(name))
                      : gltf.LoadASCIIFromString(&model, &terr, &twarn, (const char *)d, (unsigned)size,
                                                 dir_of(name));
        if (!ok)
            fail("%s: cannot parse: %s", name, terr.empty() ? "tinygltf gave no reason" : one_line(terr).c_str());
        loader l(name, model, scene);
        l.run();
        return true;
    } catch (const load_error &e) {
        prt_scene_free(scene);
        return prt_fail(err, "%s", e.message.c_str());
    } catch (const std::bad_alloc &) {
        prt_scene_free(scene);
        return prt_fail(err, "%s: out of memory", name);
    } catch (const std::exception &e) {
        prt_scene_free(scene);
        return prt_fail(err, "%s: %s", name, one_line(e.what()).c_str());
    }
}

extern "C" bool prt_scene_load_gltf(const char *path, prt_scene *scene, prt_error *err)
{
    memset(scene, 0, sizeof *scene);
    unsigned char *data;
    size_t size;
    if (!prt_read_file(path, &data, &size, err))
        return false;
    bool ok = prt_scene_load_gltf_memory(data, size, path, scene, err);
    free(data);
    return ok;
}

/* ---- Writer ---------------------------------------------------------- */

namespace {

struct writer {
    tinygltf::Model model;
    std::vector<unsigned char> &bin;

    explicit writer(std::vector<unsigned char> &b) : bin(b) {}

    int add_view(const void *data, size_t bytes, int target)
    {
        while (bin.size() % 4)
            bin.push_back(0);
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = bin.size();
        v.byteLength = bytes;
        v.target = target;
        const unsigned char *p = (const unsigned char *)data;
        bin.insert(bin.end(), p, p + bytes);
        model.bufferViews.push_back(v);
        return (int)model.bufferViews.size() - 1;
    }

    int add_accessor(const std::vector<float> &v, int comps, int type, bool minmax)
    {
        tinygltf::Accessor a;
        a.bufferView = add_view(v.data(), v.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.count = v.size() / comps;
        a.type = type;
        if (minmax) { /* required for POSITION */
            a.minValues.assign(comps, INFINITY);
            a.maxValues.assign(comps, -INFINITY);
            for (size_t k = 0; k < v.size(); k++) {
                a.minValues[k % comps] = std::fmin(a.minValues[k % comps], v[k]);
                a.maxValues[k % comps] = std::fmax(a.maxValues[k % comps], v[k]);
            }
        }
        model.accessors.push_back(a);
        return (int)model.accessors.size() - 1;
    }
};

} // namespace

extern "C" bool prt_scene_write_gltf(const char *path, const prt_scene *s, prt_error *err)
{
    try {
        const char *dot = strrchr(path, '.');
        bool glb = dot && strcmp(dot, ".glb") == 0;
        if (!glb && !(dot && strcmp(dot, ".gltf") == 0))
            fail("%s: output must end in .glb or .gltf", path);
        std::vector<unsigned char> bin;
        writer w(bin);
        tinygltf::Model &m = w.model;
        m.asset.version = "2.0";
        m.asset.generator = "prt";
        bool uses_specular = false;
        for (uint32_t k = 0; k < s->material_count; k++) {
            const prt_material &pm = s->materials[k];
            tinygltf::Material gm;
            gm.name = pm.name;
            gm.pbrMetallicRoughness.baseColorFactor.assign(pm.base_color, pm.base_color + 4);
            gm.pbrMetallicRoughness.metallicFactor = pm.metallic;
            gm.pbrMetallicRoughness.roughnessFactor = pm.roughness;
            gm.doubleSided = pm.double_sided != 0;
            if (pm.texture >= 0 && (uint32_t)pm.texture < s->texture_count)
                gm.pbrMetallicRoughness.baseColorTexture.index = pm.texture;
            if (pm.specular != 1.0f) {
                tinygltf::Value::Object o;
                o["specularFactor"] = tinygltf::Value((double)pm.specular);
                gm.extensions["KHR_materials_specular"] = tinygltf::Value(o);
                uses_specular = true;
            }
            m.materials.push_back(gm);
        }
        if (uses_specular)
            m.extensionsUsed.push_back("KHR_materials_specular");
        for (uint32_t k = 0; k < s->texture_count; k++) {
            const prt_texture &t = s->textures[k];
            tinygltf::Image img;
            img.width = t.width;
            img.height = t.height;
            img.component = 4;
            img.bits = 8;
            img.pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
            img.mimeType = "image/png";
            img.image.assign(t.rgba, t.rgba + (size_t)t.width * t.height * 4);
            m.images.push_back(img);
            tinygltf::Texture tex;
            tex.source = (int)k;
            m.textures.push_back(tex);
        }

        /* One primitive per material; a triangle's material is its first vertex's. */
        tinygltf::Mesh mesh;
        std::vector<uint32_t> remap(s->vertex_count);
        for (uint32_t mat = 0; mat < s->material_count; mat++) {
            std::vector<uint32_t> tri;
            std::vector<uint32_t> used;
            std::fill(remap.begin(), remap.end(), UINT32_MAX);
            for (uint32_t t = 0; t < s->triangle_count; t++) {
                if (s->vertex_material[s->indices[3 * (size_t)t]] != mat)
                    continue;
                for (int c = 0; c < 3; c++) {
                    uint32_t v = s->indices[3 * (size_t)t + c];
                    if (remap[v] == UINT32_MAX) {
                        remap[v] = (uint32_t)used.size();
                        used.push_back(v);
                    }
                    tri.push_back(remap[v]);
                }
            }
            if (tri.empty())
                continue;
            std::vector<float> p, n, uv, col;
            for (uint32_t v : used) {
                p.insert(p.end(), s->positions + 3 * (size_t)v, s->positions + 3 * (size_t)v + 3);
                n.insert(n.end(), s->normals + 3 * (size_t)v, s->normals + 3 * (size_t)v + 3);
                if (s->uvs)
                    uv.insert(uv.end(), s->uvs + 2 * (size_t)v, s->uvs + 2 * (size_t)v + 2);
                if (s->colors)
                    col.insert(col.end(), s->colors + 4 * (size_t)v, s->colors + 4 * (size_t)v + 4);
            }
            tinygltf::Primitive prim;
            prim.mode = TINYGLTF_MODE_TRIANGLES;
            prim.material = (int)mat;
            prim.attributes["POSITION"] = w.add_accessor(p, 3, TINYGLTF_TYPE_VEC3, true);
            prim.attributes["NORMAL"] = w.add_accessor(n, 3, TINYGLTF_TYPE_VEC3, false);
            if (s->uvs)
                prim.attributes["TEXCOORD_0"] = w.add_accessor(uv, 2, TINYGLTF_TYPE_VEC2, false);
            if (s->colors)
                prim.attributes["COLOR_0"] = w.add_accessor(col, 4, TINYGLTF_TYPE_VEC4, false);
            tinygltf::Accessor ia;
            ia.bufferView = w.add_view(tri.data(), tri.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
            ia.count = tri.size();
            ia.type = TINYGLTF_TYPE_SCALAR;
            m.accessors.push_back(ia);
            prim.indices = (int)m.accessors.size() - 1;
            mesh.primitives.push_back(prim);
        }
        if (mesh.primitives.empty())
            fail("%s: nothing to write (no triangles)", path);
        mesh.name = "scene";
        m.meshes.push_back(mesh);
        tinygltf::Node node;
        node.mesh = 0;
        node.name = "scene";
        m.nodes.push_back(node);
        tinygltf::Scene scene;
        scene.nodes.push_back(0);
        m.scenes.push_back(scene);
        m.defaultScene = 0;
        tinygltf::Buffer buffer;
        buffer.data = bin;
        m.buffers.push_back(buffer);

        std::ostringstream out;
        tinygltf::TinyGLTF gltf;
        if (!gltf.WriteGltfSceneToStream(&m, out, !glb, glb))
            fail("%s: tinygltf could not serialise the scene", path);
        std::string bytes = out.str();
        return prt_write_file_atomic(path, bytes.data(), bytes.size(), err);
    } catch (const load_error &e) {
        return prt_fail(err, "%s", e.message.c_str());
    } catch (const std::bad_alloc &) {
        return prt_fail(err, "%s: out of memory", path);
    } catch (const std::exception &e) {
        return prt_fail(err, "%s: %s", path, one_line(e.what()).c_str());
    }
}
