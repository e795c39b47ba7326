// phonglab-raw: the smallest honest Vulkan program for a lab08-like frame — a 48x96 sphere and a plane lit by
// one spot light, into an RGBA8 color and a depth target — recorded once and submitted again and again. It is
// the floor `phonglab bench` compares its own frame time with. No engine code but the shader compiler.
//
//   phonglab-raw [WIDTH HEIGHT FRAMES [OUT.ppm]]   prints: gpu_ms_median=... wall_ms_median=...
//   phonglab-raw WIDTH HEIGHT --serve              reads frame counts from stdin, prints a line for each
// With OUT.ppm it also writes the frame, which tests compare with phonglab's to prove it is the same draw.
#include "core/constants.h"
#include "vulkan/sanitizer_support.h"
#include "shaderc/shader_compiler.h"

#include <vulkan/vulkan.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <cstring>
#include <vector>

#define CHECK(call)                                                                                          \
    do {                                                                                                     \
        VkResult r_ = (call);                                                                                \
        if (r_ != VK_SUCCESS) {                                                                              \
            std::fprintf(stderr, "phonglab-raw: %s failed (%d)\n", #call, int(r_));                          \
            std::exit(1);                                                                                    \
        }                                                                                                    \
    } while (0)

namespace {

struct Vertex {
    float p[3], n[3];
};

VkPhysicalDeviceMemoryProperties memoryProperties;

uint32_t memoryType(uint32_t bits, VkMemoryPropertyFlags flags) {
    for (uint32_t i = 0; i < memoryProperties.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (memoryProperties.memoryTypes[i].propertyFlags & flags) == flags) return i;
    std::fprintf(stderr, "phonglab-raw: no memory type\n");
    std::exit(1);
}

VkDeviceMemory bind(VkDevice device, VkMemoryRequirements req, VkMemoryPropertyFlags flags) {
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, req.size,
                              memoryType(req.memoryTypeBits, flags)};
    VkDeviceMemory memory;
    CHECK(vkAllocateMemory(device, &info, nullptr, &memory));
    return memory;
}

VkBuffer hostBuffer(VkDevice device, VkDeviceSize size, VkBufferUsageFlags usage, const void* data,
                    void** mappedOut = nullptr) {
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    VkBuffer buffer;
    CHECK(vkCreateBuffer(device, &info, nullptr, &buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, buffer, &req);
    VkDeviceMemory memory =
        bind(device, req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    CHECK(vkBindBufferMemory(device, buffer, memory, 0));
    void* mapped;
    CHECK(vkMapMemory(device, memory, 0, size, 0, &mapped));
    if (data) std::memcpy(mapped, data, size);
    if (mappedOut) *mappedOut = mapped;
    return buffer;
}

struct Target {
    VkImage image;
    VkImageView view;
};

Target image(VkDevice device, uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage,
             VkImageAspectFlags aspect) {
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {w, h, 1};
    info.mipLevels = info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.usage = usage;
    Target t;
    CHECK(vkCreateImage(device, &info, nullptr, &t.image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device, t.image, &req);
    CHECK(vkBindImageMemory(device, t.image, bind(device, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT), 0));
    VkImageViewCreateInfo v{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    v.image = t.image;
    v.viewType = VK_IMAGE_VIEW_TYPE_2D;
    v.format = format;
    v.subresourceRange = {aspect, 0, 1, 0, 1};
    CHECK(vkCreateImageView(device, &v, nullptr, &t.view));
    return t;
}

// Installed: PREFIX/share/phonglab/raw beside PREFIX/bin; else the source tree it was built from.
std::string shaderDir() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::canonical("/proc/self/exe", ec);
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "phonglab" / "raw";
    return !ec && std::filesystem::is_directory(installed, ec) ? installed.string() : PHONGLAB_RAW_SHADER_DIR;
}

VkShaderModule shader(VkDevice device, const char* file, pl::ShaderStage stage) {
    pl::CompiledShader c = pl::compileShader({shaderDir() + "/" + file, stage, ""});
    if (!c.ok()) {
        std::fprintf(stderr, "%s", c.errors.c_str());
        std::exit(1);
    }
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = c.spirv.size() * 4;
    info.pCode = c.spirv.data();
    VkShaderModule m;
    CHECK(vkCreateShaderModule(device, &info, nullptr, &m));
    return m;
}

// PHONGLAB_VALIDATION=1, as for phonglab: the Khronos validation layer on, and any warning or error it
// reports fails the run, so that a floor the bench measures is a correct program.
uint32_t validationMessages = 0;

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
    ++validationMessages;
    std::fprintf(stderr, "phonglab-raw: validation: %s\n", data->pMessage);
    return VK_FALSE;
}

} // namespace

int main(int argc, char** argv) {
    uint32_t W = argc > 2 ? uint32_t(std::atoi(argv[1])) : 1920,
             H = argc > 2 ? uint32_t(std::atoi(argv[2])) : 1080;
    const bool serve = argc == 4 && std::strcmp(argv[3], "--serve") == 0;
    int frames = serve ? 1 : argc > 3 ? std::atoi(argv[3]) : 30;
    const char* ppmPath = !serve && argc > 4 ? argv[4] : nullptr;
    if (W == 0 || H == 0 || frames < 1)
        return std::fprintf(stderr, "usage: phonglab-raw [WIDTH HEIGHT (FRAMES [OUT.ppm] | --serve)]\n"), 2;

    // Instance and device: the first Vulkan 1.3 device, or the one PHONGLAB_DEVICE names.
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.apiVersion = VK_API_VERSION_1_3;
    VkInstanceCreateInfo ii{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ii.pApplicationInfo = &app;
    const char* validationEnv = std::getenv("PHONGLAB_VALIDATION");
    bool validation = validationEnv && *validationEnv && std::strcmp(validationEnv, "0") != 0;
    const char* layer = "VK_LAYER_KHRONOS_validation";
    const char* debugUtils = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = onValidationMessage;
    if (validation) {
        ii.enabledLayerCount = 1;
        ii.ppEnabledLayerNames = &layer;
        ii.enabledExtensionCount = 1;
        ii.ppEnabledExtensionNames = &debugUtils;
        ii.pNext = &messengerInfo; // messages of instance creation itself
    }
    VkInstance instance;
    CHECK(vkCreateInstance(&ii, nullptr, &instance));
    if (validation) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
        VkDebugUtilsMessengerEXT messenger;
        CHECK(create ? create(instance, &messengerInfo, nullptr, &messenger)
                     : VK_ERROR_EXTENSION_NOT_PRESENT);
    }
    uint32_t count = 0;
    vkEnumeratePhysicalDevices(instance, &count, nullptr);
    std::vector<VkPhysicalDevice> pds(count);
    vkEnumeratePhysicalDevices(instance, &count, pds.data());
    // The first device with Vulkan 1.3 (dynamic rendering and synchronization2 are core there) and a graphics
    // queue that can write timestamps.
    VkPhysicalDevice pd = VK_NULL_HANDLE;
    const char* filter = std::getenv("PHONGLAB_DEVICE");
    VkPhysicalDeviceProperties props{};
    uint32_t family = 0, timestampBits = 0;
    for (VkPhysicalDevice p : pds) {
        vkGetPhysicalDeviceProperties(p, &props);
        if ((filter && !std::strstr(props.deviceName, filter)) || props.apiVersion < VK_API_VERSION_1_3)
            continue;
        uint32_t families = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(p, &families, nullptr);
        std::vector<VkQueueFamilyProperties> qf(families);
        vkGetPhysicalDeviceQueueFamilyProperties(p, &families, qf.data());
        for (uint32_t i = 0; i < families && !pd; ++i)
            if ((qf[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) && qf[i].timestampValidBits > 0)
                pd = p, family = i, timestampBits = qf[i].timestampValidBits;
        if (pd) break;
    }
    if (!pd)
        return std::fprintf(stderr, "phonglab-raw: no Vulkan 1.3 device with a timed graphics queue\n"), 1;
    vkGetPhysicalDeviceMemoryProperties(pd, &memoryProperties);
    float priority = 1;
    VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, nullptr, 0, family, 1, &priority};
    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    f13.dynamicRendering = f13.synchronization2 = VK_TRUE;
    VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f13};
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &qi;
    VkDevice device;
    CHECK(vkCreateDevice(pd, &di, nullptr, &device));
    pl::keepDriverResident(); // ASan builds only: the driver's leaks are not this program's
    VkQueue queue;
    vkGetDeviceQueue(device, family, 0, &queue);

    // Geometry: lab08's sphere (48 rings, 96 segments, no zero-area triangles at the poles) and its floor, a
    // 40 x 28 grid, built as tools/scripts/dev/make_scenes.py builds them, indexed.
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;
    const int rings = 48, segments = 96;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s <= segments; ++s) {
            double th = pl::kPi * r / rings, ph = 2 * pl::kPi * s / segments;
            float n[3] = {float(std::sin(th) * std::cos(ph)), float(std::cos(th)),
                          float(-std::sin(th) * std::sin(ph))};
            vertices.push_back({{0.5f * n[0], 1 + 0.5f * n[1], 0.5f * n[2]}, {n[0], n[1], n[2]}});
        }
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            uint32_t a = uint32_t(r * (segments + 1) + s), b = a + segments + 1;
            if (r != 0) indices.insert(indices.end(), {a, b, a + 1});
            if (r != rings - 1) indices.insert(indices.end(), {a + 1, b, b + 1});
        }
    const uint32_t base = uint32_t(vertices.size()), nx = 40, nz = 28;
    for (uint32_t j = 0; j <= nz; ++j)
        for (uint32_t i = 0; i <= nx; ++i)
            vertices.push_back({{-5 + 10 * float(i) / nx, 0, -5 + 7 * float(j) / nz}, {0, 1, 0}});
    for (uint32_t j = 0; j < nz; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
            uint32_t a = base + j * (nx + 1) + i, b = a + nx + 1;
            indices.insert(indices.end(), {a, b, a + 1, a + 1, b, b + 1});
        }
    VkBuffer vbo = hostBuffer(device, vertices.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                              vertices.data());
    VkBuffer ibo = hostBuffer(device, indices.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, indices.data());

    // The lab's camera, light in its spot state (white, down, 30 degree cut-off, attenuation 1 / (1 + d^2))
    // and gray material, in one uniform block: lab08's values, written out by hand.
    struct {
        float viewProj[16];
        float camera[4] = {0, 1.6f, 2.5f, 0}, lightPos[4] = {0, 1, 1, float(std::cos(30 * pl::kPi / 180))},
              lightDir[4] = {0, -1, 0, 0}, lightColor[4] = {1, 1, 1, 0}, attenuation[4] = {1, 0, 1, 0},
              ambient[4] = {0.25f, 0.25f, 0.25f, 0}, emissive[4] = {0, 0, 0, 0},
              ka[4] = {0.5f, 0.5f, 0.5f, 0}, kd[4] = {0.5f, 0.5f, 0.5f, 0}, ks[4] = {0.5f, 0.5f, 0.5f, 30};
    } frame;
    {
        double t = std::tan(pl::kPi / 6), a = double(W) / H, n = 0.01, f = 200,
               c = std::cos(-15 * pl::kPi / 180), s = std::sin(-15 * pl::kPi / 180);
        // view = rotate(x, 15 deg) * translate(-(0, 1.6, 2.5)); reverse-Z perspective; +y up (negative
        // viewport)
        double view[16] = {
            1, 0, 0, 0, 0, c, -s, 0, 0, s, c, 0, 0, -(1.6 * c + 2.5 * s), -(-1.6 * s + 2.5 * c), 1};
        double proj[16] = {1 / (a * t), 0,           0,  0, 0, 1 / t,           0, 0, 0,
                           0,           n / (f - n), -1, 0, 0, n * f / (f - n), 0};
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) {
                double sum = 0;
                for (int k = 0; k < 4; ++k)
                    sum += proj[k * 4 + row] * view[col * 4 + k];
                frame.viewProj[col * 4 + row] = float(sum);
            }
    }
    VkBuffer ubo = hostBuffer(device, sizeof frame, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, &frame);

    // Descriptors and the pipeline.
    VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                                         VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT};
    VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO, nullptr, 0, 1,
                                        &binding};
    VkDescriptorSetLayout setLayout;
    CHECK(vkCreateDescriptorSetLayout(device, &sli, nullptr, &setLayout));
    VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, nullptr, 0, 1, &setLayout};
    VkPipelineLayout layout;
    CHECK(vkCreatePipelineLayout(device, &pli, nullptr, &layout));
    VkDescriptorPoolSize ps{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1};
    VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, nullptr, 0, 1, 1, &ps};
    VkDescriptorPool pool;
    CHECK(vkCreateDescriptorPool(device, &dpi, nullptr, &pool));
    VkDescriptorSetAllocateInfo dsa{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, nullptr, pool, 1,
                                    &setLayout};
    VkDescriptorSet set;
    CHECK(vkAllocateDescriptorSets(device, &dsa, &set));
    VkDescriptorBufferInfo dbi{ubo, 0, sizeof frame};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, set, 0, 0, 1,
                           VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,      nullptr, &dbi};
    vkUpdateDescriptorSets(device, 1, &w, 0, nullptr);

    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT,
         shader(device, "raw.vert", pl::ShaderStage::Vertex), "main", nullptr},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT,
         shader(device, "raw.frag", pl::ShaderStage::Fragment), "main", nullptr}};
    VkVertexInputBindingDescription vb{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription va[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                               {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
    VkPipelineVertexInputStateCreateInfo vi{
        VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO, nullptr, 0, 1, &vb, 2, va};
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkViewport viewport{0, float(H), float(W), -float(H), 0, 1};
    VkRect2D scissor{{0, 0}, {W, H}};
    VkPipelineViewportStateCreateInfo vp{
        VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO, nullptr, 0, 1, &viewport, 1, &scissor};
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.cullMode = VK_CULL_MODE_BACK_BIT;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_GREATER;
    VkPipelineColorBlendAttachmentState blend{};
    blend.colorWriteMask = 0xF;
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = 1;
    cb.pAttachments = &blend;
    const VkFormat colorFormat = VK_FORMAT_R8G8B8A8_UNORM, depthFormat = VK_FORMAT_D32_SFLOAT;
    VkPipelineRenderingCreateInfo pr{
        VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO, nullptr, 0, 1, &colorFormat, depthFormat};
    VkGraphicsPipelineCreateInfo gpi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &pr};
    gpi.stageCount = 2;
    gpi.pStages = stages;
    gpi.pVertexInputState = &vi;
    gpi.pInputAssemblyState = &ia;
    gpi.pViewportState = &vp;
    gpi.pRasterizationState = &rs;
    gpi.pMultisampleState = &ms;
    gpi.pDepthStencilState = &ds;
    gpi.pColorBlendState = &cb;
    gpi.layout = layout;
    VkPipeline pipeline;
    CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &gpi, nullptr, &pipeline));

    Target color = image(device, W, H, colorFormat,
                         VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                         VK_IMAGE_ASPECT_COLOR_BIT);
    Target depth = image(device, W, H, depthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                         VK_IMAGE_ASPECT_DEPTH_BIT);

    // Record the frame once: layouts, clear, draw, with timestamps around it.
    VkQueryPoolCreateInfo qpi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qpi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qpi.queryCount = 2;
    VkQueryPool queries;
    CHECK(vkCreateQueryPool(device, &qpi, nullptr, &queries));
    VkCommandPoolCreateInfo cpi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, nullptr, 0, family};
    VkCommandPool cmdPool;
    CHECK(vkCreateCommandPool(device, &cpi, nullptr, &cmdPool));
    VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, nullptr, cmdPool,
                                    VK_COMMAND_BUFFER_LEVEL_PRIMARY, 1};
    VkCommandBuffer cmd;
    CHECK(vkAllocateCommandBuffers(device, &cai, &cmd));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    CHECK(vkBeginCommandBuffer(cmd, &bi));
    vkCmdResetQueryPool(cmd, queries, 0, 2);
    vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, queries, 0);
    VkImageMemoryBarrier2 barriers[2] = {};
    for (int i = 0; i < 2; ++i) {
        barriers[i].sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2;
        barriers[i].srcStageMask = barriers[i].dstStageMask = VK_PIPELINE_STAGE_2_ALL_GRAPHICS_BIT;
        barriers[i].srcAccessMask = barriers[i].dstAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT;
        barriers[i].oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        barriers[i].srcQueueFamilyIndex = barriers[i].dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    }
    barriers[0].newLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    barriers[0].image = color.image;
    barriers[0].subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    barriers[1].newLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    barriers[1].image = depth.image;
    barriers[1].subresourceRange = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 2;
    dep.pImageMemoryBarriers = barriers;
    vkCmdPipelineBarrier2(cmd, &dep);
    VkRenderingAttachmentInfo ca{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    ca.imageView = color.view;
    ca.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    ca.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    VkRenderingAttachmentInfo da{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    da.imageView = depth.view;
    da.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    da.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    da.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
    ri.renderArea = scissor;
    ri.layerCount = 1;
    ri.colorAttachmentCount = 1;
    ri.pColorAttachments = &ca;
    ri.pDepthAttachment = &da;
    vkCmdBeginRendering(cmd, &ri);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout, 0, 1, &set, 0, nullptr);
    VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vbo, &offset);
    vkCmdBindIndexBuffer(cmd, ibo, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, uint32_t(indices.size()), 1, 0, 0, 0);
    vkCmdEndRendering(cmd);
    vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries, 1);
    CHECK(vkEndCommandBuffer(cmd));

    // Submit it again and again: FRAMES times after 3 warm-up frames, or with --serve as many times as each
    // line of stdin asks, answering each with one line (the bench takes turns with it so, without a process
    // start per turn).
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence;
    CHECK(vkCreateFence(device, &fi, nullptr, &fence));
    auto timeFrames = [&](int n) {
        std::vector<double> gpu, wall;
        for (int i = 0; i < n + 3; ++i) {
            auto start = std::chrono::steady_clock::now();
            VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
            si.commandBufferCount = 1;
            si.pCommandBuffers = &cmd;
            CHECK(vkQueueSubmit(queue, 1, &si, fence));
            CHECK(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX));
            CHECK(vkResetFences(device, 1, &fence));
            double elapsed =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
            uint64_t ticks[2];
            CHECK(
                vkGetQueryPoolResults(device, queries, 0, 2, sizeof ticks, ticks, 8, VK_QUERY_RESULT_64_BIT));
            if (i < 3) continue; // warm-up
            const uint64_t mask = timestampBits >= 64 ? ~0ull : (1ull << timestampBits) - 1;
            gpu.push_back(double((ticks[1] - ticks[0]) & mask) * props.limits.timestampPeriod * 1e-6);
            wall.push_back(elapsed);
        }
        std::sort(gpu.begin(), gpu.end());
        std::sort(wall.begin(), wall.end());
        std::printf("gpu_ms_median=%.3f wall_ms_median=%.3f size=%ux%u frames=%d device=%s\n",
                    gpu[gpu.size() / 2], wall[wall.size() / 2], W, H, n, props.deviceName);
        std::fflush(stdout);
    };
    if (serve) {
        int n = 0;
        while (std::scanf("%d", &n) == 1 && n > 0)
            timeFrames(n);
    } else {
        timeFrames(frames);
    }
    if (ppmPath) {
        // The last frame, copied out after the timing: color to a host buffer, then a binary PPM.
        void* pixels = nullptr;
        VkBuffer readback =
            hostBuffer(device, VkDeviceSize(W) * H * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, nullptr, &pixels);
        VkCommandBuffer copy;
        CHECK(vkAllocateCommandBuffers(device, &cai, &copy));
        CHECK(vkBeginCommandBuffer(copy, &bi));
        VkImageMemoryBarrier2 toCopy = barriers[0];
        toCopy.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        toCopy.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
        toCopy.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        toCopy.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
        toCopy.oldLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        toCopy.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        VkDependencyInfo copyDep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        copyDep.imageMemoryBarrierCount = 1;
        copyDep.pImageMemoryBarriers = &toCopy;
        vkCmdPipelineBarrier2(copy, &copyDep);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {W, H, 1};
        vkCmdCopyImageToBuffer(copy, color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback, 1, &region);
        VkMemoryBarrier2 toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
        toHost.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        toHost.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        toHost.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
        toHost.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
        VkDependencyInfo hostDep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        hostDep.memoryBarrierCount = 1;
        hostDep.pMemoryBarriers = &toHost;
        vkCmdPipelineBarrier2(copy, &hostDep);
        CHECK(vkEndCommandBuffer(copy));
        VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        si.commandBufferCount = 1;
        si.pCommandBuffers = &copy;
        CHECK(vkQueueSubmit(queue, 1, &si, fence));
        CHECK(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX));
        std::FILE* f = std::fopen(ppmPath, "wb");
        if (!f) return std::fprintf(stderr, "phonglab-raw: %s: cannot be written\n", ppmPath), 1;
        std::fprintf(f, "P6\n%u %u\n255\n", W, H);
        const auto* rgba = static_cast<const unsigned char*>(pixels);
        for (size_t i = 0; i < size_t(W) * H; ++i)
            std::fwrite(rgba + 4 * i, 1, 3, f);
        if (std::fclose(f) != 0) {
            std::remove(ppmPath); // nothing half-written stays behind
            return std::fprintf(stderr, "phonglab-raw: %s: cannot be written\n", ppmPath), 1;
        }
    }
    vkDeviceWaitIdle(device);
    if (validationMessages) {
        if (ppmPath) std::remove(ppmPath);
        return std::fprintf(stderr, "phonglab-raw: %u validation messages\n", validationMessages), 1;
    }
    return 0; // the process exit releases the rest: this program measures, it is not an example of teardown
}
