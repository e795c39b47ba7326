#include "vulkan/vk_context.h"
#include "core/error.h"
#include "vulkan/sanitizer_support.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace pl {
namespace {

const char* resultName(VkResult r) {
    switch (r) {
    case VK_NOT_READY:
        return "VK_NOT_READY";
    case VK_TIMEOUT:
        return "VK_TIMEOUT";
    case VK_ERROR_OUT_OF_HOST_MEMORY:
        return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
        return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED:
        return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST:
        return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_LAYER_NOT_PRESENT:
        return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT:
        return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT:
        return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER:
        return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_FORMAT_NOT_SUPPORTED:
        return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    case VK_ERROR_OUT_OF_DATE_KHR:
        return "VK_ERROR_OUT_OF_DATE_KHR";
    case VK_SUBOPTIMAL_KHR:
        return "VK_SUBOPTIMAL_KHR";
    case VK_ERROR_SURFACE_LOST_KHR:
        return "VK_ERROR_SURFACE_LOST_KHR";
    default:
        return "VkResult error";
    }
}

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* user) {
    auto* ctx = static_cast<Context*>(user);
    if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        ctx->validationMessages++;
        std::fprintf(stderr, "phonglab: validation: %s\n", data->pMessage);
    }
    return VK_FALSE;
}

int typeRank(VkPhysicalDeviceType type) {
    switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
        return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
        return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
        return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
        return 3;
    default:
        return 4;
    }
}

bool hasLayer(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    for (const auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

VkInstance createInstance(const std::vector<const char*>& extensions, bool validation,
                          const VkDebugUtilsMessengerCreateInfoEXT* messengerInfo) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "phonglab";
    app.apiVersion = VK_API_VERSION_1_3;
    const char* layer = "VK_LAYER_KHRONOS_validation";
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    if (validation) {
        info.enabledLayerCount = 1;
        info.ppEnabledLayerNames = &layer;
        info.pNext = messengerInfo; // also catches messages from instance creation itself
    }
    VkInstance instance = VK_NULL_HANDLE;
    VkResult r = vkCreateInstance(&info, nullptr, &instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw Error("no Vulkan 1.3 driver found (install mesa-vulkan-drivers)");
    vkCheck(r, "vkCreateInstance");
    return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
    uint32_t count = 0;
    vkEnumeratePhysicalDevices(instance, &count, nullptr);
    std::vector<VkPhysicalDevice> devices(count);
    vkEnumeratePhysicalDevices(instance, &count, devices.data());
    return devices;
}

VkPhysicalDeviceDriverProperties driverPropertiesOf(VkPhysicalDevice pd) {
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vkGetPhysicalDeviceProperties2(pd, &props);
    return driver;
}

std::string driverOf(VkPhysicalDevice pd) {
    VkPhysicalDeviceDriverProperties driver = driverPropertiesOf(pd);
    return std::string(driver.driverName) + " " + driver.driverInfo;
}

} // namespace

void vkCheck(VkResult result, const char* what) {
    if (result != VK_SUCCESS)
        throw Error(std::string("Vulkan call failed: ") + what + ": " + resultName(result));
}

const char* deviceTypeName(VkPhysicalDeviceType type) {
    switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
        return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
        return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
        return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
        return "CPU";
    default:
        return "other";
    }
}

std::vector<DeviceInfo> listDevices() {
    VkInstance instance = createInstance({}, false, nullptr);
    std::vector<DeviceInfo> out;
    for (VkPhysicalDevice pd : physicalDevices(instance)) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(pd, &p);
        out.push_back({p.deviceName, p.deviceType, p.apiVersion, driverOf(pd)});
    }
    keepDriverResident(); // ASan builds only: every driver this instance loaded keeps its name to exit
    vkDestroyInstance(instance, nullptr);
    return out;
}

namespace {

// The instance, with the validation layer and its messenger where asked for.
void createInstanceWithMessenger(Context& ctx, const ContextOptions& options) {
    const char* envValidation = std::getenv("PHONGLAB_VALIDATION");
    ctx.validation =
        options.validation || (envValidation && std::strcmp(envValidation, "0") != 0 && *envValidation);
    if (ctx.validation && !hasLayer("VK_LAYER_KHRONOS_validation"))
        throw Error("--validation: the Khronos validation layer is not installed (vulkan-validationlayers)");

    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = onValidationMessage;
    messengerInfo.pUserData = &ctx;

    std::vector<const char*> extensions = options.instanceExtensions;
    if (ctx.validation) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    ctx.instance = createInstance(extensions, ctx.validation, &messengerInfo);
    if (ctx.validation) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(ctx.instance, "vkCreateDebugUtilsMessengerEXT"));
        PL_VK(create(ctx.instance, &messengerInfo, nullptr, &ctx.messenger));
    }
}

// Device choice: the filter if given, else a discrete GPU, then integrated, virtual, and the CPU last; and
// the properties the rest of phonglab reads from it.
void choosePhysicalDevice(Context& ctx, const ContextOptions& options) {
    std::string filter = options.deviceFilter;
    if (filter.empty())
        if (const char* env = std::getenv("PHONGLAB_DEVICE")) filter = env;
    std::vector<VkPhysicalDevice> devices = physicalDevices(ctx.instance);
    int bestRank = 1 << 30;
    std::string names;
    for (VkPhysicalDevice pd : devices) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(pd, &p);
        names += (names.empty() ? "" : ", ") + std::string(p.deviceName);
        if (p.apiVersion < VK_API_VERSION_1_3) continue;
        if (!filter.empty() && std::string(p.deviceName).find(filter) == std::string::npos) continue;
        if (typeRank(p.deviceType) < bestRank) {
            bestRank = typeRank(p.deviceType);
            ctx.physicalDevice = pd;
            ctx.properties = p;
        }
    }
    if (!ctx.physicalDevice) {
        destroyContext(ctx);
        if (!filter.empty())
            throw Error("no Vulkan 1.3 device matches '" + filter + "' (devices: " + names + ")");
        throw Error("no Vulkan 1.3 device found (install mesa-vulkan-drivers for lavapipe)");
    }
    vkGetPhysicalDeviceMemoryProperties(ctx.physicalDevice, &ctx.memory);
    ctx.driverName = driverOf(ctx.physicalDevice);
    ctx.driverId = driverPropertiesOf(ctx.physicalDevice).driverID;
    VkPhysicalDeviceMaintenance3Properties maintenance3{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &maintenance3};
    vkGetPhysicalDeviceProperties2(ctx.physicalDevice, &props2);
    ctx.maxAllocationSize = maintenance3.maxMemoryAllocationSize;
}

// The first queue family with graphics; phonglab uses one queue for everything.
void chooseQueueFamily(Context& ctx) {
    uint32_t familyCount = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(ctx.physicalDevice, &familyCount, nullptr);
    std::vector<VkQueueFamilyProperties> families(familyCount);
    vkGetPhysicalDeviceQueueFamilyProperties(ctx.physicalDevice, &familyCount, families.data());
    ctx.queueFamily = UINT32_MAX;
    for (uint32_t i = 0; i < familyCount; ++i)
        if (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) {
            ctx.queueFamily = i;
            break;
        }
    if (ctx.queueFamily == UINT32_MAX)
        throw Error(std::string(ctx.properties.deviceName) + ": no graphics queue");
    ctx.timestampValidBits = families[ctx.queueFamily].timestampValidBits;
}

// PHONGLAB_WITHOUT_FEATURES=geometryShader,shaderFloat16,...: the device taken as lacking these optional
// features, so that what a device without them gets (MoltenVK has no geometryShader) is tested on any device.
void withoutFeatures(VkPhysicalDeviceFeatures& core, VkPhysicalDeviceVulkan12Features& v12) {
    const char* env = std::getenv("PHONGLAB_WITHOUT_FEATURES");
    if (!env) return;
    const std::string list = std::string(",") + env + ",";
    auto without = [&](const char* name) {
        return list.find(std::string(",") + name + ",") != std::string::npos;
    };
    if (without("geometryShader")) core.geometryShader = VK_FALSE;
    if (without("pipelineStatisticsQuery")) core.pipelineStatisticsQuery = VK_FALSE;
    if (without("samplerAnisotropy")) core.samplerAnisotropy = VK_FALSE;
    if (without("shaderFloat64")) core.shaderFloat64 = VK_FALSE;
    if (without("shaderFloat16")) v12.shaderFloat16 = VK_FALSE;
}

// The features phonglab requires and those it uses where the device has them, chained for vkCreateDevice.
// Filled in place: the chain points into the struct.
struct DeviceFeatures {
    VkPhysicalDeviceVulkan12Features features12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceVulkan13Features features13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
};

void chooseFeatures(Context& ctx, DeviceFeatures& chosen) {
    chosen.features13.pNext = &chosen.features12;
    chosen.features.pNext = &chosen.features13;
    VkPhysicalDeviceVulkan12Features& features12 = chosen.features12;
    VkPhysicalDeviceVulkan13Features& features13 = chosen.features13;
    VkPhysicalDeviceFeatures2& features = chosen.features;
    // Vulkan 1.3 core features phonglab relies on: dynamic rendering (no render pass objects) and
    // synchronization2.
    features13.dynamicRendering = VK_TRUE;
    features13.synchronization2 = VK_TRUE;
    // Optional: pipeline statistics (fragment-shader invocations) for `phonglab bench`, where the device has
    // them.
    VkPhysicalDeviceFeatures available{};
    vkGetPhysicalDeviceFeatures(ctx.physicalDevice, &available);
    VkPhysicalDeviceVulkan12Features has12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceVulkan13Features has13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES, &has12};
    VkPhysicalDeviceFeatures2 query{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &has13};
    vkGetPhysicalDeviceFeatures2(ctx.physicalDevice, &query);
    withoutFeatures(available, has12);
    features.features.pipelineStatisticsQuery = available.pipelineStatisticsQuery;
    // Required: the fragment stage counts the non-finite colors of every frame (the last check of
    // docs/lighting.md), and blended draws blend the color attachment but leave the id attachment alone.
    if (!available.fragmentStoresAndAtomics || !available.independentBlend)
        throw Error(std::string(ctx.properties.deviceName) +
                    " lacks fragmentStoresAndAtomics or independentBlend");
    // Every desktop driver and lavapipe offer both.
    features.features.fragmentStoresAndAtomics = VK_TRUE;
    features.features.independentBlend = VK_TRUE;
    // Optional: the fragment stage names its triangle by gl_PrimitiveID, which SPIR-V allows a fragment
    // shader under geometryShader, for the frames that need triangle ids or face normals
    // (FrameSettings::ids). MoltenVK lacks it; the frames that need none draw without it.
    features.features.geometryShader = available.geometryShader;
    ctx.primitiveIds = available.geometryShader == VK_TRUE;
    ctx.pipelineStatistics = available.pipelineStatisticsQuery == VK_TRUE;
    // Optional: anisotropic filtering, one variant of the bench's texture-filtering axis.
    features.features.samplerAnisotropy = available.samplerAnisotropy;
    ctx.samplerAnisotropy = available.samplerAnisotropy == VK_TRUE;
    // Optional: float16 and float64 arithmetic for the precision variants (--precision).
    features.features.shaderFloat64 = available.shaderFloat64;
    ctx.shaderFloat64 = available.shaderFloat64 == VK_TRUE;
    features12.shaderFloat16 = has12.shaderFloat16;
    ctx.shaderFloat16 = has12.shaderFloat16 == VK_TRUE;
    // Optional: maintenance4's relaxed interface matching. A lab vertex shader may write varyings its
    // fragment shader does not read (a student's own code, valid GLSL), which the validation layer otherwise
    // reports as a performance warning.
    features13.maintenance4 = has13.maintenance4;
    ctx.maintenance4 = has13.maintenance4 == VK_TRUE;
    uint32_t extensionCount = 0;
    vkEnumerateDeviceExtensionProperties(ctx.physicalDevice, nullptr, &extensionCount, nullptr);
    std::vector<VkExtensionProperties> offered(extensionCount);
    vkEnumerateDeviceExtensionProperties(ctx.physicalDevice, nullptr, &extensionCount, offered.data());
    for (const auto& e : offered)
        ctx.pipelineExecutableProperties |=
            std::strcmp(e.extensionName, VK_KHR_PIPELINE_EXECUTABLE_PROPERTIES_EXTENSION_NAME) == 0;
    ctx.featuresUsed = {"Vulkan 1.3",
                        "dynamicRendering",
                        "synchronization2",
                        "extendedDynamicState (cull mode)",
                        "fragmentStoresAndAtomics",
                        "independentBlend"};
    if (ctx.primitiveIds) ctx.featuresUsed.push_back("geometryShader (gl_PrimitiveID in the fragment stage)");
    if (ctx.pipelineStatistics) ctx.featuresUsed.push_back("pipelineStatisticsQuery");
    if (ctx.shaderFloat16) ctx.featuresUsed.push_back("shaderFloat16");
    if (ctx.shaderFloat64) ctx.featuresUsed.push_back("shaderFloat64");
    if (ctx.samplerAnisotropy) ctx.featuresUsed.push_back("samplerAnisotropy");
    if (ctx.maintenance4) ctx.featuresUsed.push_back("maintenance4");
    // What a device without each optional feature cannot do (`phonglab info`, docs/architecture.md).
    const std::pair<bool, const char*> lacking[] = {
        {ctx.primitiveIds, "geometryShader: no triangle ids (render --exposure, compare, bench, the viewer's "
                           "auto exposure, scenes whose normals can vanish, --msaa 4)"},
        {ctx.pipelineStatistics, "pipelineStatisticsQuery: bench counts no fragment invocations"},
        {ctx.samplerAnisotropy, "samplerAnisotropy: bench's anisotropic filtering case"},
        {ctx.shaderFloat16, "shaderFloat16: --precision float16"},
        {ctx.shaderFloat64, "shaderFloat64: --precision float64"},
        {ctx.maintenance4,
         "maintenance4: lab shaders whose vertex stage writes what the fragment stage never "
         "reads draw with a validation warning"}};
    for (const auto& [has, what] : lacking)
        if (!has) ctx.featuresLacking.push_back(what);
}

// The logical device with its queue and command pool.
void createDevice(Context& ctx, const ContextOptions& options) {
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queueInfo.queueFamilyIndex = ctx.queueFamily;
    queueInfo.queueCount = 1;
    queueInfo.pQueuePriorities = &priority;

    DeviceFeatures chosen;
    chooseFeatures(ctx, chosen);
    std::vector<const char*> deviceExtensions;
    if (options.presentation) deviceExtensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &chosen.features};
    deviceInfo.queueCreateInfoCount = 1;
    deviceInfo.pQueueCreateInfos = &queueInfo;
    deviceInfo.enabledExtensionCount = uint32_t(deviceExtensions.size());
    deviceInfo.ppEnabledExtensionNames = deviceExtensions.data();
    PL_VK(vkCreateDevice(ctx.physicalDevice, &deviceInfo, nullptr, &ctx.device));
    keepDriverResident(); // ASan builds only: the driver's leaks told apart from phonglab's
    vkGetDeviceQueue(ctx.device, ctx.queueFamily, 0, &ctx.queue);

    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    poolInfo.queueFamilyIndex = ctx.queueFamily;
    PL_VK(vkCreateCommandPool(ctx.device, &poolInfo, nullptr, &ctx.commandPool));
}

} // namespace

void createContext(Context& ctx, const ContextOptions& options) {
    createInstanceWithMessenger(ctx, options);
    choosePhysicalDevice(ctx, options);
    chooseQueueFamily(ctx);
    createDevice(ctx, options);
}

void destroyContext(Context& ctx) {
    if (ctx.device) {
        vkDeviceWaitIdle(ctx.device);
        if (ctx.commandPool) vkDestroyCommandPool(ctx.device, ctx.commandPool, nullptr);
        vkDestroyDevice(ctx.device, nullptr);
    }
    if (ctx.messenger) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(ctx.instance, "vkDestroyDebugUtilsMessengerEXT"));
        destroy(ctx.instance, ctx.messenger, nullptr);
    }
    if (ctx.instance) vkDestroyInstance(ctx.instance, nullptr);
    ctx.commandPool = VK_NULL_HANDLE;
    ctx.device = VK_NULL_HANDLE;
    ctx.messenger = VK_NULL_HANDLE;
    ctx.instance = VK_NULL_HANDLE;
}

void checkValidation(const Context& ctx) {
    if (ctx.validationMessages > 0)
        throw Error("the validation layer reported " + std::to_string(ctx.validationMessages.load()) +
                    " message(s); see above");
}

CommandSlot createCommandSlot(Context& ctx, bool signaled) {
    CommandSlot slot;
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = ctx.commandPool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    PL_VK(vkAllocateCommandBuffers(ctx.device, &alloc, &slot.cmd));
    VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if (signaled) fenceInfo.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    VkResult result = vkCreateFence(ctx.device, &fenceInfo, nullptr, &slot.fence);
    if (result != VK_SUCCESS) {
        vkFreeCommandBuffers(ctx.device, ctx.commandPool, 1, &slot.cmd);
        vkCheck(result, "vkCreateFence");
    }
    return slot;
}

void destroyCommandSlot(Context& ctx, CommandSlot& slot) {
    if (slot.fence) vkDestroyFence(ctx.device, slot.fence, nullptr);
    if (slot.cmd) vkFreeCommandBuffers(ctx.device, ctx.commandPool, 1, &slot.cmd);
    slot = {};
}

void beginCommands(const CommandSlot& slot) {
    PL_VK(vkResetCommandBuffer(slot.cmd, 0));
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    PL_VK(vkBeginCommandBuffer(slot.cmd, &begin));
}

void submitCommands(Context& ctx, const CommandSlot& slot) {
    PL_VK(vkEndCommandBuffer(slot.cmd));
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &slot.cmd;
    PL_VK(vkQueueSubmit(ctx.queue, 1, &submit, slot.fence));
}

void submitOnce(Context& ctx, const std::function<void(VkCommandBuffer)>& record) {
    CommandSlot slot = createCommandSlot(ctx);
    try {
        beginCommands(slot);
        record(slot.cmd);
        submitCommands(ctx, slot);
        PL_VK(vkWaitForFences(ctx.device, 1, &slot.fence, VK_TRUE, UINT64_MAX));
    } catch (...) {
        destroyCommandSlot(ctx, slot);
        throw;
    }
    destroyCommandSlot(ctx, slot);
}

} // namespace pl
