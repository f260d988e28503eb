// OpenImageIO adapter: the only place that includes OpenImageIO. It exposes
// the plain C interface of image.h (prt_image_read / prt_image_write).
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <sys/stat.h>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "core/fileio.h"
#include "image/image.h"
}

using namespace OIIO;

static std::string one_line(std::string s)
{
    for (char &c : s)
        if (c == '\n' || c == '\r')
            c = ' ';
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    return s.empty() ? std::string("unknown error") : s;
}

extern "C" bool prt_image_read(const char *path, int want_channels, prt_image *img, prt_error *err)
{
    *img = prt_image{};
    if (!prt_file_exists(path))
        return prt_fail(err, "%s: no such file", path);
    auto in = ImageInput::open(path);
    if (!in) {
        std::string msg = one_line(geterror());
        return prt_fail(err, "%s: cannot read image: %s", path, msg.c_str());
    }
    const ImageSpec &spec = in->spec();
    int w = spec.width, h = spec.height, nc = spec.nchannels;
    if (w <= 0 || h <= 0 || nc <= 0 || (long long)w * h > (1LL << 28)) {
        in->close();
        return prt_fail(err, "%s: unsupported image size %dx%d with %d channels", path, w, h, nc);
    }
    /* A header can claim any size; allocating for it before a pixel is read
     * lets a 70-byte file take gigabytes (found by fuzz_image). No real
     * encoding stores a pixel in under 1/1024 byte (zlib's ratio is at most
     * ~1032:1; RLE .hdr needs ~1/16 byte), so beyond one megapixel a larger
     * claim than 1024 pixels per byte of file is corrupt. */
    struct stat st;
    if (stat(path, &st) == 0 && (long long)w * h > (1LL << 20) + 1024LL * (long long)st.st_size) {
        in->close();
        return prt_fail(err, "%s: header claims %dx%d pixels, far more than its %lld bytes can hold (truncated or corrupt)",
                        path, w, h, (long long)st.st_size);
    }
    std::vector<float> raw((size_t)w * h * nc);
    /* Scanline files one scanline at a time: read_image converts through a
     * buffer of up to 256 scanlines whatever the height, so a 60-byte .hdr
     * claiming one 955555-pixel scanline made OpenImageIO allocate 2.9 GB
     * (found by fuzz_image). Tiled files read whole (buffers of one tile row). */
    bool ok = true;
    if (spec.tile_width == 0)
        for (int y = 0; y < h && ok; y++)
            ok = in->read_scanline(spec.y + y, spec.z, TypeDesc::FLOAT, &raw[(size_t)y * w * nc]);
    else
        ok = in->read_image(0, 0, 0, nc, TypeDesc::FLOAT, raw.data());
    if (!ok) {
        std::string msg = one_line(in->geterror());
        in->close();
        return prt_fail(err, "%s: cannot decode image: %s", path, msg.c_str());
    }
    in->close();
    int out_nc = want_channels > 0 ? want_channels : nc;
    if (!prt_image_create(img, w, h, out_nc, err))
        return false;
    for (size_t p = 0; p < (size_t)w * h; p++) {
        const float *src = &raw[p * nc];
        float *dst = img->pixels + p * out_nc;
        for (int c = 0; c < out_nc; c++) {
            float v;
            if (c < 3)
                v = (nc >= 3 || (c < nc && out_nc < 3)) ? src[c] : src[0]; // grey replicated
            else
                v = (nc >= 4) ? src[3] : (nc == 2) ? src[1] : 1.0f; // missing alpha: opaque
            dst[c] = v;
        }
    }
    return true;
}

extern "C" bool prt_image_write(const char *path, const prt_image *img, prt_error *err)
{
    char tmp[4096];
    if (!prt_temp_path(path, tmp, sizeof tmp, err))
        return false;
    const char *dot = strrchr(path, '.');
    bool png = dot && (strcasecmp(dot, ".png") == 0);
    auto out = ImageOutput::create(tmp);
    if (!out)
        return prt_fail(err, "%s: cannot write this image format", path);
    ImageSpec spec(img->width, img->height, img->channels, png ? TypeDesc::UINT8 : TypeDesc::FLOAT);
    if (img->channels == 4)
        spec.alpha_channel = 3;
    if (!png)
        spec.attribute("compression", "zip");
    if (!out->open(tmp, spec)) {
        std::string msg = one_line(out->geterror());
        return prt_fail(err, "%s: cannot create: %s", path, msg.c_str());
    }
    bool ok = out->write_image(TypeDesc::FLOAT, img->pixels);
    ok = out->close() && ok;
    if (!ok) {
        std::string msg = one_line(out->geterror());
        std::remove(tmp);
        return prt_fail(err, "%s: write failed: %s", path, msg.c_str());
    }
    return prt_commit_temp(tmp, path, err);
}
