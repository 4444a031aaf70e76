// The Vulkan context: lavapipe by default, device selection, validation messages, and one
// clear line when there is no driver at all.
#include <gtest/gtest.h>

#include <cstdlib>

#include "harness/core/error.h"
#include "harness/vulkan/compute.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

TEST(Context, LavapipeIsTheDefault) {
  if (std::getenv("SHADERCONF_DEVICE")) GTEST_SKIP() << "SHADERCONF_DEVICE selects another device";
  EXPECT_TRUE(gpu().info().is_lavapipe()) << gpu().info().label();
  EXPECT_NE(gpu().info().driver_info.find("Mesa"), std::string::npos);
}

TEST(Context, AnUnknownDeviceNameListsTheDevices) {
  try {
    Context c({"no-such-gpu-anywhere", false});
    FAIL() << "a device was chosen";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no Vulkan device matches 'no-such-gpu-anywhere'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(gpu().info().name), std::string::npos) << msg;
  }
}

TEST(Context, ValidationMessagesAreCollected) {
  Context c({"", true});
  if (!c.validation_enabled()) GTEST_SKIP() << "validation layer not installed";
  // A buffer of size 0 violates VUID-VkBufferCreateInfo-size-00912.
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = 0;
  bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer b = VK_NULL_HANDLE;
  vkCreateBuffer(c.device(), &bi, nullptr, &b);
  if (b) vkDestroyBuffer(c.device(), b, nullptr);
  const auto msgs = c.take_validation_messages();
  ASSERT_FALSE(msgs.empty());
  EXPECT_NE(msgs[0].find("00912"), std::string::npos) << msgs[0];
}

// Asked for and not installed, the validation layer is left out (the instance is made again
// without it), never an error: its presence is not asked before the instance.
TEST(Context, AValidationLayerThatIsNotInstalledIsLeftOut) {
  const char* old = std::getenv("VK_LAYER_PATH");
  const std::string saved = old ? old : "";
  setenv("VK_LAYER_PATH", "/nonexistent/explicit_layer.d", 1);
  {
    Context c({"", true});
    EXPECT_FALSE(c.validation_enabled());
    EXPECT_NE(c.device(), VK_NULL_HANDLE);
  }
  if (old) setenv("VK_LAYER_PATH", saved.c_str(), 1);
  else unsetenv("VK_LAYER_PATH");
  Context again({"", true});
  EXPECT_EQ(again.validation_enabled(), gpu().validation_enabled()) << "the layer where it is installed";
}

TEST(Context, NoDriverSaysWhatToInstall) {
  const char* old = std::getenv("VK_DRIVER_FILES");
  const std::string saved = old ? old : "";
  setenv("VK_DRIVER_FILES", "/nonexistent/icd.json", 1);
  try {
    Context c({"", false});
    FAIL() << "a context was created without a driver";
  } catch (const NoDriverError& e) {
    EXPECT_NE(std::string(e.what()).find("apt-get install mesa-vulkan-drivers"), std::string::npos) << e.what();
  }
  if (old) setenv("VK_DRIVER_FILES", saved.c_str(), 1);
  else unsetenv("VK_DRIVER_FILES");
}

}  // namespace
}  // namespace sc::testing
