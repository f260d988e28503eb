/* prt_scene to glTF (scene.h's prt_scene_write_gltf), for `prt scene` and
 * the tests: one mesh with a primitive per material, float attributes,
 * uint32 indices, base-colour textures as PNG and KHR_materials_specular
 * where the factor is not 1; serialised by tinygltf as .glb or .gltf. */
#include "scene/gltf_internal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "core/fileio.h"
}

using namespace prt_gltf;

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
