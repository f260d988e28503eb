// Dear ImGui behind ui.h's C interface: the one C++ file of prt view.
// Everything here is mechanism (contexts, backends, fonts, input, widget
// wrappers); what the panel shows is decided in panel.c.
// prt's C headers have no extern "C" of their own.
extern "C" {
#include "core/error.h"
#include "gpu/gpu.h"
}
#include "view/ui.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

// ImGui's headers are not ours to fix: their warnings stay off, ours on.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include "imgui.h"
#include "backends/imgui_impl_glfw.h"
#include "backends/imgui_impl_vulkan.h"
#pragma GCC diagnostic pop
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#define MAX_ITEMS 128
#define MAX_IMAGES 128
#define FONT_FILE "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#define FONT_PIXELS 15.0f /* DejaVu; ImGui's own font is made for 13 */

namespace {

struct item {
    char name[64];
    ImVec2 min, max;
    bool visible;                  // not scrolled out of the panel
    bool slider;
    double lo, hi;
    float usable_min, usable_size; // where the slider's value runs, as ImGui's SliderBehavior
};

} // namespace

struct prt_ui {
    GLFWwindow *window;
    float scale;                // sizes and glyphs (the window's content scale)
    float layout;               // sizes in window units: scale / framebuffer scale
    bool fonts_dirty;
    prt_gpu *gpu;
    VkFormat format;
    bool backend;
    VkDescriptorPool pool;
    prt_ui_image_fn image_fn;
    void *image_user;
    prt_ui_image_draw images[MAX_IMAGES];
    int image_count;
    VkCommandBuffer cmd;        // during prt_ui_record, for the image callback
    ImDrawData *draw_data;
    bool draw;
    int shown_frames;           // consecutive frames drawn: the layout settles in two
    bool scripted, script_down;
    float script_x, script_y;
    item items[MAX_ITEMS], last[MAX_ITEMS]; // this frame's and the last frame's widgets
    int item_count, last_count;
    char scroll_to[64];         // a script's target scrolled out of the panel: bring it in
};

static prt_ui *g_ui;            // ImGui's context is global; so is its one panel
static VkResult g_vk_result = VK_SUCCESS;

static void check_vk(VkResult r)
{
    if (r != VK_SUCCESS && g_vk_result == VK_SUCCESS)
        g_vk_result = r;
}

static bool vk_failed(const char *what, prt_error *err)
{
    if (g_vk_result == VK_SUCCESS)
        return false;
    prt_fail(err, "view: panel: %s: %s", what, prt_vk_result_name(g_vk_result));
    g_vk_result = VK_SUCCESS;
    return true;
}

// The name a script uses: the label up to "##".
static void record(const char *label)
{
    prt_ui *ui = g_ui;
    if (ui->item_count >= MAX_ITEMS)
        return;
    item *it = &ui->items[ui->item_count++];
    *it = item();
    const char *end = strstr(label, "##");
    size_t n = end ? (size_t)(end - label) : strlen(label);
    snprintf(it->name, sizeof it->name, "%.*s", (int)n, label);
    it->min = ImGui::GetItemRectMin();
    it->max = ImGui::GetItemRectMax();
    it->visible = ImGui::IsItemVisible();
    if (ui->scroll_to[0] && strcasecmp(ui->scroll_to, it->name) == 0) { // as a user scrolls to it
        ImGui::SetScrollFromPosY(0.5f * (it->min.y + it->max.y) - ImGui::GetWindowPos().y, 0.5f);
        ui->scroll_to[0] = '\0';
    }
}

static void build_style_and_fonts(prt_ui *ui)
{
    // On X11 and Windows the framebuffer is in window units and the content
    // scale says how large things should be; where the framebuffer is
    // larger than the window (macOS, scaled Wayland) that factor is in the
    // framebuffer scale already: layout in window units, glyphs at full
    // resolution.
    int ww, wh, fw, fh;
    glfwGetWindowSize(ui->window, &ww, &wh);
    glfwGetFramebufferSize(ui->window, &fw, &fh);
    float fb = ww > 0 && fw > 0 ? (float)fw / (float)ww : 1.0f;
    float layout = ui->layout = ui->scale / (fb > 0 ? fb : 1.0f);
    ImGuiStyle &style = ImGui::GetStyle();
    style = ImGuiStyle();
    ImGui::StyleColorsDark(&style);
    style.WindowRounding = 5;
    style.FrameRounding = 3;
    style.GrabRounding = 3;
    style.Colors[ImGuiCol_WindowBg].w = 0.86f; // the scene shows through a little
    style.ScaleAllSizes(layout);
    ImGuiIO &io = ImGui::GetIO();
    io.Fonts->Clear();
    struct stat st;
    ImFont *font = NULL;
    if (stat(FONT_FILE, &st) == 0)
        font = io.Fonts->AddFontFromFileTTF(FONT_FILE, FONT_PIXELS * ui->scale);
    if (!font) {
        ImFontConfig cfg;
        cfg.SizePixels = 13.0f * ui->scale;
        io.Fonts->AddFontDefault(&cfg);
    }
    io.FontGlobalScale = 1.0f / fb;
    ui->fonts_dirty = false;
}

extern "C" {

bool prt_ui_create(prt_ui **out, GLFWwindow *window, float scale, prt_error *err)
{
    *out = NULL;
    if (g_ui)
        return prt_fail(err, "view: panel: one panel per process");
    prt_ui *ui = new prt_ui(); // value-initialised: zeroes
    ui->window = window;
    ui->scale = scale > 0 ? scale : 1;
    ui->fonts_dirty = true;
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = NULL; // no imgui.ini in the working directory
    // install_callbacks: ImGui's GLFW callbacks call the window's own first.
    if (!ImGui_ImplGlfw_InitForVulkan(window, true)) {
        ImGui::DestroyContext();
        delete ui;
        return prt_fail(err, "view: panel: ImGui's GLFW backend failed to start");
    }
    g_ui = ui;
    *out = ui;
    return true;
}

bool prt_ui_attach(prt_ui *ui, prt_gpu *gpu, VkRenderPass pass, VkFormat format, uint32_t image_count,
                   prt_error *err)
{
    if (ui->backend && ui->format == format && !ui->fonts_dirty)
        return true; // ImGui's pipeline fits every render pass of this format
    vkDeviceWaitIdle(gpu->device);
    if (ui->backend)
        ImGui_ImplVulkan_Shutdown();
    ui->backend = false;
    if (ui->pool)
        vkDestroyDescriptorPool(gpu->device, ui->pool, NULL);
    ui->pool = VK_NULL_HANDLE;
    ui->gpu = gpu;
    if (ui->fonts_dirty)
        build_style_and_fonts(ui);
    VkDescriptorPoolSize size = {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
    VkDescriptorPoolCreateInfo pci = {};
    pci.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
    pci.maxSets = 1; // the font's set
    pci.poolSizeCount = 1;
    pci.pPoolSizes = &size;
    if (!VK_CHECK(vkCreateDescriptorPool(gpu->device, &pci, NULL, &ui->pool)))
        return false;
    ImGui_ImplVulkan_InitInfo info = {};
    info.Instance = gpu->instance;
    info.PhysicalDevice = gpu->physical;
    info.Device = gpu->device;
    info.QueueFamily = gpu->queue_family;
    info.Queue = gpu->queue;
    info.DescriptorPool = ui->pool;
    info.MinImageCount = 2;
    // Vertex buffers are a ring of ImageCount: at least the frames in flight.
    info.ImageCount = image_count > 2 ? image_count : 2;
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = check_vk;
    if (!ImGui_ImplVulkan_Init(&info, pass) || vk_failed("ImGui_ImplVulkan_Init", err))
        return prt_fail(err, "view: panel: ImGui's Vulkan backend failed to start");
    ui->backend = true;
    ui->format = format;
    VkCommandBuffer cmd;
    if (!prt_gpu_cmd_begin(gpu, &cmd, err))
        return false;
    ImGui_ImplVulkan_CreateFontsTexture(cmd);
    if (!prt_gpu_cmd_submit_wait(gpu, cmd, err))
        return false;
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    return !vk_failed("font upload", err);
}

void prt_ui_set_scale(prt_ui *ui, float scale)
{
    if (scale > 0 && scale != ui->scale) {
        ui->scale = scale;
        ui->fonts_dirty = true;
    }
}

float prt_ui_scale(const prt_ui *ui)
{
    return ui->scale;
}

void prt_ui_destroy(prt_ui *ui)
{
    if (!ui)
        return;
    if (ui->backend) {
        vkDeviceWaitIdle(ui->gpu->device);
        ImGui_ImplVulkan_Shutdown();
    }
    if (ui->pool)
        vkDestroyDescriptorPool(ui->gpu->device, ui->pool, NULL);
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    g_ui = NULL;
    delete ui;
}

void prt_ui_set_image_fn(prt_ui *ui, prt_ui_image_fn fn, void *user)
{
    ui->image_fn = fn;
    ui->image_user = user;
}

void prt_ui_script_mouse(prt_ui *ui, float x, float y, bool down)
{
    ui->scripted = true;
    ui->script_x = x;
    ui->script_y = y;
    ui->script_down = down;
}

void prt_ui_begin_frame(prt_ui *ui)
{
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    if (ui->scripted) { // after the GLFW backend read the real pointer: replace it
        ImGuiIO &io = ImGui::GetIO();
        io.MousePos = ImVec2(ui->script_x, ui->script_y);
        for (int i = 0; i < IM_ARRAYSIZE(io.MouseDown); i++)
            io.MouseDown[i] = i == 0 && ui->script_down;
        io.MouseWheel = io.MouseWheelH = 0;
    }
    ImGui::NewFrame();
    memcpy(ui->last, ui->items, sizeof ui->items);
    ui->last_count = ui->item_count;
    ui->item_count = 0;
    ui->image_count = 0;
}

void prt_ui_end_frame(prt_ui *ui, bool draw)
{
    ImGui::Render();
    ui->draw = draw;
    ui->shown_frames = draw ? ui->shown_frames + 1 : 0;
    if (!draw) // nothing drawn: nothing to aim at
        ui->item_count = 0;
}

bool prt_ui_record(prt_ui *ui, VkCommandBuffer cmd, prt_error *err)
{
    if (!ui->draw || !ui->backend)
        return true;
    ui->cmd = cmd;
    ui->draw_data = ImGui::GetDrawData();
    ImGui_ImplVulkan_RenderDrawData(ui->draw_data, cmd);
    ui->cmd = VK_NULL_HANDLE;
    return !vk_failed("ImGui_ImplVulkan_RenderDrawData", err);
}

bool prt_ui_wants_mouse(const prt_ui *ui)
{
    return ui->draw && ImGui::GetIO().WantCaptureMouse;
}

bool prt_ui_wants_text(const prt_ui *ui)
{
    return ui->draw && ImGui::GetIO().WantTextInput;
}

bool prt_ui_target(prt_ui *ui, const char *name, bool has_value, double value, float *x, float *y)
{
    if (ui->shown_frames < 3) // an auto-sized window moves its content in its first frames
        return false;
    for (int i = 0; i < ui->last_count; i++) {
        const item *it = &ui->last[i];
        if (strcasecmp(it->name, name) != 0)
            continue;
        if (!it->visible) { // scrolled out: scroll to it in the next frame, aim after that
            snprintf(ui->scroll_to, sizeof ui->scroll_to, "%s", name);
            return false;
        }
        *y = 0.5f * (it->min.y + it->max.y);
        *x = 0.5f * (it->min.x + it->max.x);
        if (has_value && it->slider) {
            double t = (value - it->lo) / (it->hi - it->lo);
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            *x = it->usable_min + (float)t * it->usable_size;
        }
        return true;
    }
    return false;
}

// ---- Widgets ---------------------------------------------------------------

static float scaled(float v)
{
    return v * g_ui->layout;
}

bool prt_ui_panel_begin(const char *title, float x, float y, float w)
{
    ImVec2 display = ImGui::GetIO().DisplaySize;
    float m = scaled(x), top = scaled(y);
    float width = scaled(w) < display.x - 2 * m ? scaled(w) : display.x - 2 * m;
    ImGui::SetNextWindowPos(ImVec2(m, top), ImGuiCond_FirstUseEver);
    // Its own height, up to the display's: a small window scrolls the panel.
    float max_h = display.y - top - m > 1 ? display.y - top - m : 1;
    ImGui::SetNextWindowSizeConstraints(ImVec2(width, 0), ImVec2(width, max_h));
    return ImGui::Begin(title, NULL, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
}

void prt_ui_panel_end(void)
{
    ImGui::End();
}

bool prt_ui_section(const char *label, bool open)
{
    bool r = ImGui::CollapsingHeader(label, open ? ImGuiTreeNodeFlags_DefaultOpen : 0);
    record(label); // a click opens or closes it
    return r;
}

void prt_ui_text(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    ImGui::TextV(fmt, ap);
    va_end(ap);
}

void prt_ui_text_dim(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    ImGui::TextDisabledV(fmt, ap);
    va_end(ap);
}

void prt_ui_label(const char *text)
{
    ImGui::AlignTextToFramePadding();
    ImGui::TextUnformatted(text);
}

void prt_ui_same_line(float spacing)
{
    ImGui::SameLine(0.0f, spacing < 0 ? -1.0f : scaled(spacing));
}

void prt_ui_same_line_at(float x)
{
    ImGui::SameLine(scaled(x));
}

void prt_ui_separator(void)
{
    ImGui::Separator();
}

void prt_ui_disabled_begin(bool disabled)
{
    ImGui::BeginDisabled(disabled);
}

void prt_ui_disabled_end(void)
{
    ImGui::EndDisabled();
}

bool prt_ui_button(const char *label)
{
    bool r = ImGui::Button(label);
    record(label);
    return r;
}

bool prt_ui_radio(const char *label, bool active)
{
    bool r = ImGui::RadioButton(label, active);
    record(label);
    return r;
}

bool prt_ui_checkbox(const char *label, bool *v)
{
    bool r = ImGui::Checkbox(label, v);
    record(label);
    return r;
}

bool prt_ui_slider(const char *label, double *v, double min, double max, const char *fmt)
{
    float x0 = ImGui::GetCursorScreenPos().x, w = ImGui::CalcItemWidth();
    bool r = ImGui::SliderScalar(label, ImGuiDataType_Double, v, &min, &max, fmt, ImGuiSliderFlags_AlwaysClamp);
    record(label);
    if (g_ui->item_count > 0) { // the value's track, as ImGui's SliderBehavior lays it out
        item *it = &g_ui->items[g_ui->item_count - 1];
        const float pad = 2.0f;
        float track = w - 2 * pad, grab = ImGui::GetStyle().GrabMinSize;
        grab = grab < track ? grab : track;
        it->slider = true;
        it->lo = min;
        it->hi = max;
        it->usable_min = x0 + pad + 0.5f * grab;
        it->usable_size = track - grab;
    }
    return r;
}

bool prt_ui_angles(const char *label, double deg[3])
{
    const double lo = -360, hi = 360;
    bool r = ImGui::DragScalarN(label, ImGuiDataType_Double, deg, 3, 0.5f, &lo, &hi, "%.1f\xc2\xb0");
    record(label);
    for (int i = 0; r && i < 3; i++) {
        while (deg[i] > 180)
            deg[i] -= 360;
        while (deg[i] <= -180)
            deg[i] += 360;
    }
    return r;
}

static void image_callback(const ImDrawList *, const ImDrawCmd *cmd)
{
    prt_ui *ui = g_ui;
    if (!ui->image_fn)
        return;
    prt_ui_image_draw d = *(const prt_ui_image_draw *)cmd->UserCallbackData;
    ImVec2 off = ui->draw_data->DisplayPos, s = ui->draw_data->FramebufferScale;
    d.x0 = (d.x0 - off.x) * s.x;
    d.x1 = (d.x1 - off.x) * s.x;
    d.y0 = (d.y0 - off.y) * s.y;
    d.y1 = (d.y1 - off.y) * s.y;
    d.clip[0] = (cmd->ClipRect.x - off.x) * s.x;
    d.clip[1] = (cmd->ClipRect.y - off.y) * s.y;
    d.clip[2] = (cmd->ClipRect.z - off.x) * s.x;
    d.clip[3] = (cmd->ClipRect.w - off.y) * s.y;
    ui->image_fn(ui->image_user, ui->cmd, &d);
}

// Queues the caller's image at [p, p + size] (ImGui coordinates).
static void add_image(int image, ImVec2 p, ImVec2 size, const float uv[4])
{
    prt_ui *ui = g_ui;
    if (ui->image_count >= MAX_IMAGES || image < 0)
        return;
    prt_ui_image_draw *d = &ui->images[ui->image_count++];
    *d = prt_ui_image_draw{image, p.x, p.y, p.x + size.x, p.y + size.y, uv[0], uv[1], uv[2], uv[3], {0, 0, 0, 0}};
    ImDrawList *dl = ImGui::GetWindowDrawList();
    dl->AddCallback(image_callback, d);
    dl->AddCallback(ImDrawCallback_ResetRenderState, NULL); // ImGui's pipeline and buffers again
}

void prt_ui_image(int image, float w, float h, const float uv[4])
{
    ImVec2 p = ImGui::GetCursorScreenPos(), size(scaled(w), scaled(h));
    add_image(image, p, size, uv);
    ImGui::Dummy(size);
}

bool prt_ui_image_row(const char *label, bool selected, int image, float w, float h, const float uv[4])
{
    ImVec2 p = ImGui::GetCursorScreenPos(), size(scaled(w), scaled(h));
    char id[96];
    snprintf(id, sizeof id, "##row %s", label);
    bool r = ImGui::Selectable(id, selected, 0, ImVec2(0, size.y));
    record(label);
    add_image(image, p, size, uv);
    float gap = ImGui::GetStyle().ItemSpacing.x;
    ImVec2 text(p.x + size.x + gap, p.y + 0.5f * (size.y - ImGui::GetTextLineHeight()));
    const char *hidden = strstr(label, "##");
    ImGui::GetWindowDrawList()->AddText(text, ImGui::GetColorU32(ImGuiCol_Text), label, hidden);
    return r;
}

void prt_ui_stacked_graph(const char *label, const float *values, int series, int n, const uint32_t *colors,
                          float max_value, float h)
{
    ImVec2 p = ImGui::GetCursorScreenPos();
    ImVec2 size(ImGui::GetContentRegionAvail().x, scaled(h));
    ImDrawList *dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(p, ImVec2(p.x + size.x, p.y + size.y), ImGui::GetColorU32(ImGuiCol_FrameBg));
    float bar = n > 0 ? size.x / (float)n : 0;
    for (int i = 0; i < n && max_value > 0; i++) {
        float y = p.y + size.y;
        for (int k = 0; k < series; k++) {
            float v = values[k * n + i] / max_value * size.y;
            v = v < 0 ? 0 : v > y - p.y ? y - p.y : v;
            if (v > 0)
                dl->AddRectFilled(ImVec2(p.x + i * bar, y - v), ImVec2(p.x + (i + 1) * bar, y), colors[k]);
            y -= v;
        }
    }
    dl->AddText(ImVec2(p.x + 3, p.y + 1), ImGui::GetColorU32(ImGuiCol_TextDisabled), label);
    ImGui::Dummy(size);
    record(label);
}

void prt_ui_legend(uint32_t color, const char *text)
{
    float s = ImGui::GetTextLineHeight() * 0.7f;
    ImVec2 p = ImGui::GetCursorScreenPos();
    float dy = 0.5f * (ImGui::GetTextLineHeight() - s);
    ImGui::GetWindowDrawList()->AddRectFilled(ImVec2(p.x, p.y + dy), ImVec2(p.x + s, p.y + dy + s), color);
    ImGui::Dummy(ImVec2(s, ImGui::GetTextLineHeight()));
    ImGui::SameLine();
    ImGui::TextUnformatted(text);
}

} // extern "C"
