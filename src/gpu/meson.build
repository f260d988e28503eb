prt_sources += files('device.c', 'resources.c')
prt_deps += vulkan_dep
