/* glTF to prt_scene: the public loaders of scene.h (prt_scene_load_gltf,
 * prt_scene_load_gltf_memory) and what they turn into the C scene: the
 * default scene's node hierarchy (transforms, cycles, instancing bounds),
 * its triangle primitives, materials and base-colour textures.
 *
 * Debian's libtinygltf-dev ships tinygltf 2.7 as a prebuilt shared library
 * (nlohmann json, stb_image and stb_image_write compiled in, linked against
 * libstb), so the adapter includes tiny_gltf.h for the declarations only and
 * never defines TINYGLTF_IMPLEMENTATION. Image decoding (PNG, JPEG) is the
 * library's default stb loader, behind a size check (stbi_info_from_memory,
 * from Debian's libstb, which tinygltf links anyway) so that a small file
 * declaring a huge image is an error rather than a giant allocation.
 *
 * Every node, mesh, material, texture and image index is checked here
 * before use; accessors are read and checked by gltf_accessors.cpp. */
#include <stb_image.h>

#include "scene/gltf_internal.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

extern "C" {
#include "core/fileio.h"
}

using namespace prt_gltf;

namespace {

/* Far beyond what a bake can handle; a bound on memory for hostile files
 * (a node DAG can instance a mesh exponentially often). */
#define PRT_MAX_SCENE_VERTICES (1u << 26)

struct loader : accessor_reader {
    prt_scene *scene;

    std::vector<float> pos, nrm, uv, col;
    std::vector<uint32_t> idx, vmat;
    bool want_uvs = false, any_colors = false;
    std::vector<int> mat_texcoord;     /* per prt material: TEXCOORD set of its texture */
    int default_material = -1;         /* prt index of the appended glTF default material */
    bool warned_mode = false, warned_no_position = false;
    std::vector<int> node_stack;
    size_t node_visits = 0;

    loader(const char *p, const tinygltf::Model &m, prt_scene *s) : accessor_reader(p, m), scene(s) {}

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
