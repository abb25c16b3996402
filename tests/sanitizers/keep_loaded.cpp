// Preloaded into every process of the sanitizer test run (.ci/run): dlclose() does nothing, so
// the Vulkan layer and driver the loader unloads at vkDestroyInstance stay mapped until exit,
// when LeakSanitizer looks. Their allocations then carry their names, which is what
// lsan.supp matches; unloaded, they would be anonymous addresses that nothing can match.
extern "C" int dlclose(void*) { return 0; }
