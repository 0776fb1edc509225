#include "vulkan_util.h"

#include <vulkan/vulkan.h>

#include <cstring>

#include "glsl_validate.h"

namespace sdf::test {
namespace {

constexpr const char* kVertex = R"(#version 450
void main() {
  vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

// Everything made, destroyed in reverse order of making.
struct Vk {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice gpu = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t family = 0;
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkBuffer uniforms = VK_NULL_HANDLE, readback = VK_NULL_HANDLE;
  VkDeviceMemory image_mem = VK_NULL_HANDLE, uniform_mem = VK_NULL_HANDLE, readback_mem = VK_NULL_HANDLE;
  VkRenderPass pass = VK_NULL_HANDLE;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkCommandPool commands = VK_NULL_HANDLE;
  ~Vk() {
    if (device) {
      vkDeviceWaitIdle(device);
      vkDestroyCommandPool(device, commands, nullptr);
      vkDestroyDescriptorPool(device, pool, nullptr);
      vkDestroyPipeline(device, pipeline, nullptr);
      vkDestroyPipelineLayout(device, layout, nullptr);
      vkDestroyDescriptorSetLayout(device, set_layout, nullptr);
      vkDestroyShaderModule(device, frag, nullptr);
      vkDestroyShaderModule(device, vert, nullptr);
      vkDestroyFramebuffer(device, framebuffer, nullptr);
      vkDestroyRenderPass(device, pass, nullptr);
      vkDestroyImageView(device, view, nullptr);
      vkDestroyImage(device, image, nullptr);
      vkDestroyBuffer(device, uniforms, nullptr);
      vkDestroyBuffer(device, readback, nullptr);
      for (VkDeviceMemory m : {image_mem, uniform_mem, readback_mem}) vkFreeMemory(device, m, nullptr);
      vkDestroyDevice(device, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
  }
};

bool make_device(Vk& vk, std::string& log) {
  VkApplicationInfo app{.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO, .pApplicationName = "sdfc_tests",
                        .apiVersion = VK_API_VERSION_1_0};
  VkInstanceCreateInfo ii{.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, .pApplicationInfo = &app};
  if (vkCreateInstance(&ii, nullptr, &vk.instance) != VK_SUCCESS) return log = "vkCreateInstance failed", false;
  uint32_t n = 1;
  VkResult r = vkEnumeratePhysicalDevices(vk.instance, &n, &vk.gpu);
  if ((r != VK_SUCCESS && r != VK_INCOMPLETE) || n == 0) return log = "no Vulkan physical device", false;
  uint32_t families = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(vk.gpu, &families, nullptr);
  std::vector<VkQueueFamilyProperties> props(families);
  vkGetPhysicalDeviceQueueFamilyProperties(vk.gpu, &families, props.data());
  for (vk.family = 0; vk.family < families && !(props[vk.family].queueFlags & VK_QUEUE_GRAPHICS_BIT); ++vk.family) {}
  if (vk.family == families) return log = "no graphics queue", false;
  float priority = 1;
  VkDeviceQueueCreateInfo qi{.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, .queueFamilyIndex = vk.family,
                             .queueCount = 1, .pQueuePriorities = &priority};
  VkDeviceCreateInfo di{.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, .queueCreateInfoCount = 1, .pQueueCreateInfos = &qi};
  if (vkCreateDevice(vk.gpu, &di, nullptr, &vk.device) != VK_SUCCESS) return log = "vkCreateDevice failed", false;
  vkGetDeviceQueue(vk.device, vk.family, 0, &vk.queue);
  return true;
}

// Memory of these requirements with these properties, bound by the caller.
bool allocate(Vk& vk, const VkMemoryRequirements& req, VkMemoryPropertyFlags flags, VkDeviceMemory& out) {
  VkPhysicalDeviceMemoryProperties mp;
  vkGetPhysicalDeviceMemoryProperties(vk.gpu, &mp);
  for (uint32_t i = 0; i < mp.memoryTypeCount; ++i) {
    if (!(req.memoryTypeBits & (1u << i)) || (mp.memoryTypes[i].propertyFlags & flags) != flags) continue;
    VkMemoryAllocateInfo ai{.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, .allocationSize = req.size, .memoryTypeIndex = i};
    return vkAllocateMemory(vk.device, &ai, nullptr, &out) == VK_SUCCESS;
  }
  return false;
}

bool make_buffer(Vk& vk, VkDeviceSize size, VkBufferUsageFlags usage, VkBuffer& buf, VkDeviceMemory& mem) {
  VkBufferCreateInfo bi{.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, .size = size, .usage = usage,
                        .sharingMode = VK_SHARING_MODE_EXCLUSIVE};
  if (vkCreateBuffer(vk.device, &bi, nullptr, &buf) != VK_SUCCESS) return false;
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(vk.device, buf, &req);
  constexpr VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  return allocate(vk, req, host, mem) && vkBindBufferMemory(vk.device, buf, mem, 0) == VK_SUCCESS;
}

bool make_target(Vk& vk, int w, int h) {
  VkImageCreateInfo ii{.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO, .imageType = VK_IMAGE_TYPE_2D,
                       .format = VK_FORMAT_R8G8B8A8_UNORM, .extent = {uint32_t(w), uint32_t(h), 1}, .mipLevels = 1,
                       .arrayLayers = 1, .samples = VK_SAMPLE_COUNT_1_BIT, .tiling = VK_IMAGE_TILING_OPTIMAL,
                       .usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                       .sharingMode = VK_SHARING_MODE_EXCLUSIVE, .initialLayout = VK_IMAGE_LAYOUT_UNDEFINED};
  if (vkCreateImage(vk.device, &ii, nullptr, &vk.image) != VK_SUCCESS) return false;
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(vk.device, vk.image, &req);
  if (!allocate(vk, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, vk.image_mem) ||
      vkBindImageMemory(vk.device, vk.image, vk.image_mem, 0) != VK_SUCCESS)
    return false;
  VkImageViewCreateInfo vi{.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO, .image = vk.image,
                           .viewType = VK_IMAGE_VIEW_TYPE_2D, .format = VK_FORMAT_R8G8B8A8_UNORM,
                           .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
  if (vkCreateImageView(vk.device, &vi, nullptr, &vk.view) != VK_SUCCESS) return false;
  // Left in TRANSFER_SRC_OPTIMAL for the copy after the pass.
  VkAttachmentDescription color{.format = VK_FORMAT_R8G8B8A8_UNORM, .samples = VK_SAMPLE_COUNT_1_BIT,
                                .loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR, .storeOp = VK_ATTACHMENT_STORE_OP_STORE,
                                .stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE,
                                .stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE,
                                .initialLayout = VK_IMAGE_LAYOUT_UNDEFINED,
                                .finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL};
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS, .colorAttachmentCount = 1,
                           .pColorAttachments = &ref};
  VkRenderPassCreateInfo pi{.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO, .attachmentCount = 1,
                            .pAttachments = &color, .subpassCount = 1, .pSubpasses = &sub};
  if (vkCreateRenderPass(vk.device, &pi, nullptr, &vk.pass) != VK_SUCCESS) return false;
  VkFramebufferCreateInfo fi{.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO, .renderPass = vk.pass,
                             .attachmentCount = 1, .pAttachments = &vk.view, .width = uint32_t(w),
                             .height = uint32_t(h), .layers = 1};
  return vkCreateFramebuffer(vk.device, &fi, nullptr, &vk.framebuffer) == VK_SUCCESS;
}

bool make_module(Vk& vk, const std::vector<uint32_t>& words, VkShaderModule& out) {
  VkShaderModuleCreateInfo si{.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO,
                              .codeSize = words.size() * sizeof(uint32_t), .pCode = words.data()};
  return vkCreateShaderModule(vk.device, &si, nullptr, &out) == VK_SUCCESS;
}

bool make_pipeline(Vk& vk, int w, int h) {
  VkDescriptorSetLayoutBinding b{.binding = 0, .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                                 .descriptorCount = 1, .stageFlags = VK_SHADER_STAGE_FRAGMENT_BIT};
  VkDescriptorSetLayoutCreateInfo si{.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO, .bindingCount = 1,
                                     .pBindings = &b};
  if (vkCreateDescriptorSetLayout(vk.device, &si, nullptr, &vk.set_layout) != VK_SUCCESS) return false;
  VkPipelineLayoutCreateInfo li{.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 1,
                                .pSetLayouts = &vk.set_layout};
  if (vkCreatePipelineLayout(vk.device, &li, nullptr, &vk.layout) != VK_SUCCESS) return false;
  VkPipelineShaderStageCreateInfo stages[2] = {
      {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_VERTEX_BIT,
       .module = vk.vert, .pName = "main"},
      {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_FRAGMENT_BIT,
       .module = vk.frag, .pName = "main"}};
  VkPipelineVertexInputStateCreateInfo input{.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  VkPipelineInputAssemblyStateCreateInfo assembly{.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO,
                                                  .topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST};
  VkViewport viewport{0, 0, float(w), float(h), 0, 1};
  VkRect2D scissor{{0, 0}, {uint32_t(w), uint32_t(h)}};
  VkPipelineViewportStateCreateInfo vp{.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO,
                                       .viewportCount = 1, .pViewports = &viewport, .scissorCount = 1,
                                       .pScissors = &scissor};
  VkPipelineRasterizationStateCreateInfo raster{.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO,
                                                .polygonMode = VK_POLYGON_MODE_FILL, .cullMode = VK_CULL_MODE_NONE,
                                                .lineWidth = 1};
  VkPipelineMultisampleStateCreateInfo ms{.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO,
                                          .rasterizationSamples = VK_SAMPLE_COUNT_1_BIT};
  VkPipelineColorBlendAttachmentState blend{.colorWriteMask = 0xf};
  VkPipelineColorBlendStateCreateInfo cb{.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO,
                                         .attachmentCount = 1, .pAttachments = &blend};
  VkGraphicsPipelineCreateInfo gi{.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, .stageCount = 2,
                                  .pStages = stages, .pVertexInputState = &input, .pInputAssemblyState = &assembly,
                                  .pViewportState = &vp, .pRasterizationState = &raster, .pMultisampleState = &ms,
                                  .pColorBlendState = &cb, .layout = vk.layout, .renderPass = vk.pass};
  return vkCreateGraphicsPipelines(vk.device, VK_NULL_HANDLE, 1, &gi, nullptr, &vk.pipeline) == VK_SUCCESS;
}

VkDescriptorSet bind_uniforms(Vk& vk, VkDeviceSize size) {
  VkDescriptorPoolSize ps{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1};
  VkDescriptorPoolCreateInfo pi{.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 1,
                                .poolSizeCount = 1, .pPoolSizes = &ps};
  if (vkCreateDescriptorPool(vk.device, &pi, nullptr, &vk.pool) != VK_SUCCESS) return VK_NULL_HANDLE;
  VkDescriptorSetAllocateInfo ai{.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, .descriptorPool = vk.pool,
                                 .descriptorSetCount = 1, .pSetLayouts = &vk.set_layout};
  VkDescriptorSet set = VK_NULL_HANDLE;
  if (vkAllocateDescriptorSets(vk.device, &ai, &set) != VK_SUCCESS) return VK_NULL_HANDLE;
  VkDescriptorBufferInfo bi{vk.uniforms, 0, size};
  VkWriteDescriptorSet wr{.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = set, .dstBinding = 0,
                          .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, .pBufferInfo = &bi};
  vkUpdateDescriptorSets(vk.device, 1, &wr, 0, nullptr);
  return set;
}

// Records the pass and the copy to the readback buffer, submits, waits.
bool draw_and_copy(Vk& vk, VkDescriptorSet set, int w, int h) {
  VkCommandPoolCreateInfo pi{.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, .queueFamilyIndex = vk.family};
  if (vkCreateCommandPool(vk.device, &pi, nullptr, &vk.commands) != VK_SUCCESS) return false;
  VkCommandBufferAllocateInfo ai{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, .commandPool = vk.commands,
                                 .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 1};
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  if (vkAllocateCommandBuffers(vk.device, &ai, &cmd) != VK_SUCCESS) return false;
  VkCommandBufferBeginInfo bi{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  vkBeginCommandBuffer(cmd, &bi);
  VkClearValue clear{};
  VkRenderPassBeginInfo rp{.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO, .renderPass = vk.pass,
                           .framebuffer = vk.framebuffer, .renderArea = {{0, 0}, {uint32_t(w), uint32_t(h)}},
                           .clearValueCount = 1, .pClearValues = &clear};
  vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, vk.pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, vk.layout, 0, 1, &set, 0, nullptr);
  vkCmdDraw(cmd, 3, 1, 0, 0);
  vkCmdEndRenderPass(cmd);
  VkBufferImageCopy copy{.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                         .imageExtent = {uint32_t(w), uint32_t(h), 1}};
  vkCmdCopyImageToBuffer(cmd, vk.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, vk.readback, 1, &copy);
  VkMemoryBarrier host{.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                       .dstAccessMask = VK_ACCESS_HOST_READ_BIT};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &host, 0, nullptr, 0,
                       nullptr);
  if (vkEndCommandBuffer(cmd) != VK_SUCCESS) return false;
  VkSubmitInfo si{.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &cmd};
  return vkQueueSubmit(vk.queue, 1, &si, VK_NULL_HANDLE) == VK_SUCCESS && vkQueueWaitIdle(vk.queue) == VK_SUCCESS;
}

bool fill(Vk& vk, VkDeviceMemory mem, const void* data, size_t size, bool to_device) {
  void* p = nullptr;
  if (vkMapMemory(vk.device, mem, 0, size, 0, &p) != VK_SUCCESS) return false;
  to_device ? std::memcpy(p, data, size) : std::memcpy(const_cast<void*>(data), p, size);
  vkUnmapMemory(vk.device, mem);
  return true;
}

}  // namespace

std::optional<Image> vulkan_draw(const std::vector<uint32_t>& fragment_spirv, const std::vector<uint8_t>& uniforms,
                                 int width, int height, std::string& log) {
  Vk vk;
  if (!make_device(vk, log)) return std::nullopt;
  auto vert = compile_spirv(kVertex, ShaderStage::Vertex, log);
  if (!vert || !make_module(vk, *vert, vk.vert) || !make_module(vk, fragment_spirv, vk.frag))
    return log += "\nshader module failed", std::nullopt;
  if (!make_target(vk, width, height) || !make_pipeline(vk, width, height)) return log = "pipeline failed", std::nullopt;
  size_t pixels = size_t(width) * size_t(height) * 4, block = std::max<size_t>(uniforms.size(), 16);
  if (!make_buffer(vk, block, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, vk.uniforms, vk.uniform_mem) ||
      !make_buffer(vk, pixels, VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk.readback, vk.readback_mem) ||
      !fill(vk, vk.uniform_mem, uniforms.data(), uniforms.size(), true))
    return log = "buffers failed", std::nullopt;
  VkDescriptorSet set = bind_uniforms(vk, block);
  if (!set || !draw_and_copy(vk, set, width, height)) return log = "draw failed", std::nullopt;
  Image img{.width = width, .height = height, .rgba = std::vector<uint8_t>(pixels)};
  if (!fill(vk, vk.readback_mem, img.rgba.data(), pixels, false)) return log = "readback failed", std::nullopt;
  return img;
}

}  // namespace sdf::test
