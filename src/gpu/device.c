/* Instance, debug messenger, physical-device choice, logical device. */
#include "gpu/gpu.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *prt_vk_result_name(VkResult r)
{
    switch (r) {
#define R(x) case x: return #x;
        R(VK_SUCCESS) R(VK_NOT_READY) R(VK_TIMEOUT) R(VK_EVENT_SET) R(VK_EVENT_RESET)
        R(VK_INCOMPLETE) R(VK_ERROR_OUT_OF_HOST_MEMORY) R(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        R(VK_ERROR_INITIALIZATION_FAILED) R(VK_ERROR_DEVICE_LOST) R(VK_ERROR_MEMORY_MAP_FAILED)
        R(VK_ERROR_LAYER_NOT_PRESENT) R(VK_ERROR_EXTENSION_NOT_PRESENT)
        R(VK_ERROR_FEATURE_NOT_PRESENT) R(VK_ERROR_INCOMPATIBLE_DRIVER)
        R(VK_ERROR_TOO_MANY_OBJECTS) R(VK_ERROR_FORMAT_NOT_SUPPORTED) R(VK_ERROR_FRAGMENTED_POOL)
        R(VK_ERROR_UNKNOWN) R(VK_ERROR_OUT_OF_POOL_MEMORY) R(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        R(VK_ERROR_FRAGMENTATION) R(VK_ERROR_SURFACE_LOST_KHR)
        R(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR) R(VK_SUBOPTIMAL_KHR) R(VK_ERROR_OUT_OF_DATE_KHR)
        R(VK_ERROR_VALIDATION_FAILED_EXT)
#undef R
    default:
        return "VkResult(unknown)";
    }
}

bool prt_vk_check(VkResult r, const char *file, int line, const char *call, prt_error *err)
{
    if (r == VK_SUCCESS)
        return true;
    /* Keep the call text short: the function name is what matters. */
    char name[96];
    size_t n = strcspn(call, "(");
    if (n >= sizeof name)
        n = sizeof name - 1;
    memcpy(name, call, n);
    name[n] = '\0';
    prt_fail(err, "%s:%d: %s: %s", file, line, name, prt_vk_result_name(r));
    return false;
}

static VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT type,
                                                     const VkDebugUtilsMessengerCallbackDataEXT *data,
                                                     void *user)
{
    prt_gpu *gpu = user;
    if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        gpu->validation_messages++;
        fprintf(stderr, "prt: vulkan %s: %s\n",
                severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "error" : "warning",
                data->pMessage);
    }
    return VK_FALSE;
}

static bool env_flag(const char *name)
{
    const char *v = getenv(name);
    return v && *v && strcmp(v, "0") != 0;
}

static bool has_layer(const char *name)
{
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, NULL);
    VkLayerProperties *p = calloc(n ? n : 1, sizeof *p);
    if (!p)
        return false;
    vkEnumerateInstanceLayerProperties(&n, p);
    bool found = false;
    for (uint32_t i = 0; i < n; i++)
        found |= strcmp(p[i].layerName, name) == 0;
    free(p);
    return found;
}

static bool has_instance_ext(const char *layer, const char *name)
{
    uint32_t n = 0;
    vkEnumerateInstanceExtensionProperties(layer, &n, NULL);
    VkExtensionProperties *p = calloc(n ? n : 1, sizeof *p);
    if (!p)
        return false;
    vkEnumerateInstanceExtensionProperties(layer, &n, p);
    bool found = false;
    for (uint32_t i = 0; i < n; i++)
        found |= strcmp(p[i].extensionName, name) == 0;
    free(p);
    return found;
}

static const char *type_name(VkPhysicalDeviceType t)
{
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
    }
}

static int type_rank(VkPhysicalDeviceType t)
{
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
    }
}

static bool contains_nocase(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    for (const char *h = hay; *h; h++) {
        size_t k = 0;
        while (k < n && h[k] && tolower((unsigned char)h[k]) == tolower((unsigned char)needle[k]))
            k++;
        if (k == n)
            return true;
    }
    return n == 0;
}

/* A queue family with graphics + compute (+ present to surface); -1 if none. */
static int pick_queue_family(VkPhysicalDevice pd, VkSurfaceKHR surface)
{
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, NULL);
    VkQueueFamilyProperties q[32];
    if (n > 32)
        n = 32;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, q);
    for (uint32_t i = 0; i < n; i++) {
        VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
        if ((q[i].queueFlags & need) != need)
            continue;
        if (surface) {
            VkBool32 ok = VK_FALSE;
            vkGetPhysicalDeviceSurfaceSupportKHR(pd, i, surface, &ok);
            if (!ok)
                continue;
        }
        return (int)i;
    }
    return -1;
}

bool prt_gpu_list_devices(void *file, prt_error *err)
{
    FILE *f = file;
    VkInstance inst;
    VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO, .pApplicationName = "prt",
                             .apiVersion = VK_API_VERSION_1_2};
    VkInstanceCreateInfo ci = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, .pApplicationInfo = &app};
    if (vkCreateInstance(&ci, NULL, &inst) != VK_SUCCESS)
        return prt_fail(err, "no Vulkan driver found (vkCreateInstance failed)");
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(inst, &n, NULL);
    VkPhysicalDevice pds[16];
    if (n > 16)
        n = 16;
    vkEnumeratePhysicalDevices(inst, &n, pds);
    for (uint32_t i = 0; i < n; i++) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(pds[i], &p);
        fprintf(f, "%u: %s (%s, Vulkan %u.%u)\n", i, p.deviceName, type_name(p.deviceType),
                VK_API_VERSION_MAJOR(p.apiVersion), VK_API_VERSION_MINOR(p.apiVersion));
    }
    vkDestroyInstance(inst, NULL);
    return true;
}

bool prt_gpu_create(prt_gpu *gpu, const prt_gpu_params *params, prt_error *err)
{
    static const prt_gpu_params defaults;
    if (!params)
        params = &defaults;
    memset(gpu, 0, sizeof *gpu);
    gpu->validation = params->validation || env_flag("PRT_VALIDATION");

    const char *layers[1];
    uint32_t layer_count = 0;
    const char *exts[32];
    uint32_t ext_count = 0;
    for (uint32_t i = 0; i < params->instance_extension_count && ext_count < 30; i++)
        exts[ext_count++] = params->instance_extensions[i];
    bool sync_validation = false;
    if (gpu->validation) {
        const char *layer = "VK_LAYER_KHRONOS_validation";
        if (!has_layer(layer))
            return prt_fail(err, "validation requested (PRT_VALIDATION) but %s is not installed "
                                 "(Debian: vulkan-validationlayers)", layer);
        layers[layer_count++] = layer;
        sync_validation = has_instance_ext(layer, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
        if (sync_validation)
            exts[ext_count++] = VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME;
    }
    bool debug_utils = gpu->validation && has_instance_ext(NULL, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (debug_utils)
        exts[ext_count++] = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;

    VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO, .pApplicationName = "prt",
                             .apiVersion = VK_API_VERSION_1_2};
    VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features = {.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT,
                                        .enabledValidationFeatureCount = 1,
                                        .pEnabledValidationFeatures = enables};
    VkDebugUtilsMessengerCreateInfoEXT mci = {
        .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT,
        .pNext = sync_validation ? &features : NULL,
        .messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                           VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
        .messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT,
        .pfnUserCallback = debug_callback,
        .pUserData = gpu};
    VkInstanceCreateInfo ici = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO,
                                .pNext = debug_utils ? (void *)&mci : sync_validation ? (void *)&features : NULL,
                                .pApplicationInfo = &app,
                                .enabledLayerCount = layer_count, .ppEnabledLayerNames = layers,
                                .enabledExtensionCount = ext_count, .ppEnabledExtensionNames = exts};
    VkResult r = vkCreateInstance(&ici, NULL, &gpu->instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED) {
        gpu->instance = VK_NULL_HANDLE;
        return prt_fail_code(err, PRT_ERROR_NO_DEVICE,
                             "no Vulkan device: no Vulkan 1.2 driver found (install mesa-vulkan-drivers for lavapipe)");
    }
    if (!VK_CHECK(r)) {
        gpu->instance = VK_NULL_HANDLE;
        return false;
    }
    if (debug_utils) {
        PFN_vkCreateDebugUtilsMessengerEXT create =
            (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(gpu->instance, "vkCreateDebugUtilsMessengerEXT");
        mci.pNext = NULL;
        if (create && !VK_CHECK(create(gpu->instance, &mci, NULL, &gpu->messenger)))
            goto fail;
    }
    if (params->create_surface && !params->create_surface(gpu->instance, params->surface_user, &gpu->surface)) {
        prt_fail(err, "could not create a window surface");
        goto fail;
    }

    uint32_t n = 0;
    vkEnumeratePhysicalDevices(gpu->instance, &n, NULL);
    VkPhysicalDevice pds[16];
    if (n > 16)
        n = 16;
    vkEnumeratePhysicalDevices(gpu->instance, &n, pds);
    if (n == 0) {
        prt_gpu_destroy(gpu);
        return prt_fail_code(err, PRT_ERROR_NO_DEVICE, "no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
    }
    const char *sel = params->device;
    if (!sel || !*sel)
        sel = getenv("PRT_DEVICE");
    if (sel && !*sel)
        sel = NULL;
    int best = -1, best_rank = 99;
    for (uint32_t i = 0; i < n; i++) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(pds[i], &p);
        bool ok = p.apiVersion >= VK_API_VERSION_1_2 && pick_queue_family(pds[i], gpu->surface) >= 0;
        if (sel) {
            char *end;
            long idx = strtol(sel, &end, 10);
            bool match = (*end == '\0') ? idx == (long)i : contains_nocase(p.deviceName, sel);
            if (match) {
                if (!ok) {
                    prt_fail(err, "device '%s' (%s) lacks Vulkan 1.2 or a graphics+compute%s queue",
                             sel, p.deviceName, gpu->surface ? "+present" : "");
                    goto fail;
                }
                best = (int)i;
                break;
            }
            continue;
        }
        if (ok && type_rank(p.deviceType) < best_rank) {
            best = (int)i;
            best_rank = type_rank(p.deviceType);
        }
    }
    if (best < 0) {
        if (sel)
            prt_fail(err, "no Vulkan device matches '%s' (see 'vulkaninfo --summary')", sel);
        else
            prt_fail(err, "no Vulkan device with Vulkan 1.2 and a graphics+compute queue");
        goto fail;
    }
    gpu->physical = pds[best];
    vkGetPhysicalDeviceProperties(gpu->physical, &gpu->props);
    vkGetPhysicalDeviceMemoryProperties(gpu->physical, &gpu->mem_props);
    gpu->queue_family = (uint32_t)pick_queue_family(gpu->physical, gpu->surface);
    gpu->max_storage_range = gpu->props.limits.maxStorageBufferRange;
    VkPhysicalDeviceMaintenance3Properties m3 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceProperties2 p2 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, .pNext = &m3};
    vkGetPhysicalDeviceProperties2(gpu->physical, &p2);
    gpu->max_allocation = m3.maxMemoryAllocationSize;

    float prio = 1.0f;
    VkDeviceQueueCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO,
                                   .queueFamilyIndex = gpu->queue_family, .queueCount = 1,
                                   .pQueuePriorities = &prio};
    const char *dev_exts[1];
    uint32_t dev_ext_count = 0;
    if (gpu->surface) {
        dev_exts[dev_ext_count++] = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
        gpu->swapchain = true;
    }
    VkDeviceCreateInfo dci = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO,
                              .queueCreateInfoCount = 1, .pQueueCreateInfos = &qci,
                              .enabledExtensionCount = dev_ext_count, .ppEnabledExtensionNames = dev_exts};
    if (!VK_CHECK(vkCreateDevice(gpu->physical, &dci, NULL, &gpu->device)))
        goto fail;
    vkGetDeviceQueue(gpu->device, gpu->queue_family, 0, &gpu->queue);
    VkCommandPoolCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                                   .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
                                   .queueFamilyIndex = gpu->queue_family};
    if (!VK_CHECK(vkCreateCommandPool(gpu->device, &pci, NULL, &gpu->pool)))
        goto fail;
    VkFenceCreateInfo fci = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if (!VK_CHECK(vkCreateFence(gpu->device, &fci, NULL, &gpu->fence)))
        goto fail;
    return true;
fail:
    prt_gpu_destroy(gpu);
    return false;
}

void prt_gpu_destroy(prt_gpu *gpu)
{
    if (!gpu)
        return;
    if (gpu->device) {
        vkDeviceWaitIdle(gpu->device);
        if (gpu->fence)
            vkDestroyFence(gpu->device, gpu->fence, NULL);
        if (gpu->pool)
            vkDestroyCommandPool(gpu->device, gpu->pool, NULL);
        vkDestroyDevice(gpu->device, NULL);
    }
    if (gpu->instance) {
        if (gpu->surface)
            vkDestroySurfaceKHR(gpu->instance, gpu->surface, NULL);
        if (gpu->messenger) {
            PFN_vkDestroyDebugUtilsMessengerEXT destroy = (PFN_vkDestroyDebugUtilsMessengerEXT)
                vkGetInstanceProcAddr(gpu->instance, "vkDestroyDebugUtilsMessengerEXT");
            if (destroy)
                destroy(gpu->instance, gpu->messenger, NULL);
        }
        vkDestroyInstance(gpu->instance, NULL);
    }
    int messages = gpu->validation_messages;
    memset(gpu, 0, sizeof *gpu);
    gpu->validation_messages = messages; /* tests read it after destroy */
}
