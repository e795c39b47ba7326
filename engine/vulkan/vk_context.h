#pragma once
// The Vulkan instance, the chosen device and its queue: what every other Vulkan file takes as its first
// argument.
#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace pl {

void vkCheck(VkResult result, const char* what);
#define PL_VK(call) ::pl::vkCheck((call), #call)

struct ContextOptions {
    bool validation = false;  // Khronos validation layer; any warning or error it reports fails the run
    std::string deviceFilter; // substring of the device name; empty: PHONGLAB_DEVICE, then the default
    std::vector<const char*> instanceExtensions; // e.g. the window system's, for the viewer
    bool presentation = false;                   // enable VK_KHR_swapchain on the device
};

struct DeviceInfo {
    std::string name;
    VkPhysicalDeviceType type;
    uint32_t apiVersion;
    std::string driver;
};

struct Context {
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t queueFamily = 0;
    VkCommandPool commandPool = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties{};
    VkPhysicalDeviceMemoryProperties memory{};
    VkDeviceSize maxAllocationSize = 0; // the largest single allocation the driver makes (maintenance3)
    std::string driverName;
    VkDriverId driverId = VkDriverId(0);
    bool validation = false;
    std::atomic<uint32_t> validationMessages{0}; // warnings and errors the layer reported
    std::vector<std::string> featuresUsed;
    std::vector<std::string>
        featuresLacking;             // optional ones the device lacks, each with what is then unavailable
    bool primitiveIds = false;       // geometryShader: the fragment stage may read gl_PrimitiveID
    bool pipelineStatistics = false; // pipelineStatisticsQuery is enabled
    uint32_t timestampValidBits = 0; // of the queue's timestamps; 0: none
    bool shaderFloat16 = false, shaderFloat64 = false; // enabled for the precision variants
    bool samplerAnisotropy = false;                    // enabled for the bench's anisotropic filtering
    bool maintenance4 = false;                 // relaxed stage interfaces, for lab shaders (lab_renderer.h)
    bool pipelineExecutableProperties = false; // VK_KHR_pipeline_executable_properties is offered
};

// The context is created in place: the messenger's callback holds its address.
void createContext(Context& ctx, const ContextOptions& options);
void destroyContext(Context& ctx);

// Fails with a pl::Error when the validation layer reported anything so far.
void checkValidation(const Context& ctx);

std::vector<DeviceInfo> listDevices();
const char* deviceTypeName(VkPhysicalDeviceType type);

// A primary command buffer and the fence its submissions signal: what submitOnce, the bench's timed frames
// and each of the viewer's frames in flight record and wait on. `signaled`: the fence starts signaled, for a
// loop that waits before it records.
struct CommandSlot {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
};
CommandSlot createCommandSlot(Context& ctx, bool signaled = false);
void destroyCommandSlot(Context& ctx, CommandSlot& slot);
// Resets the command buffer and begins it for one submission.
void beginCommands(const CommandSlot& slot);
// Ends the command buffer and submits it, signaling the slot's fence.
void submitCommands(Context& ctx, const CommandSlot& slot);

// Records with `record`, submits, and waits: for uploads, readbacks and headless frames.
void submitOnce(Context& ctx, const std::function<void(VkCommandBuffer)>& record);

} // namespace pl
