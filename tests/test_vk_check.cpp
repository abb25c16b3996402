// VK_CHECK: a failed call names the call, the VkResult and where; success and positive codes pass.
#include "gpu/vk_check.h"

#include <gtest/gtest.h>

namespace vkdemo {

static VkResult failing() { return VK_ERROR_OUT_OF_DEVICE_MEMORY; }

TEST(VkCheck, FailureNamesCallResultAndPlace) {
  try {
    VK_CHECK(failing());
    FAIL() << "VK_CHECK did not throw";
  } catch (const VulkanError& e) {
    std::string what = e.what();
    EXPECT_EQ(e.result, VK_ERROR_OUT_OF_DEVICE_MEMORY);
    EXPECT_NE(what.find("failing()"), std::string::npos) << what;
    EXPECT_NE(what.find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos) << what;
    EXPECT_NE(what.find("test_vk_check.cpp:"), std::string::npos) << what;
  }
}

TEST(VkCheck, SuccessAndStatusCodesPass) {
  EXPECT_NO_THROW(VK_CHECK(VK_SUCCESS));
  EXPECT_NO_THROW(VK_CHECK(VK_INCOMPLETE)); // positive codes are not failures
}

TEST(VkCheck, ResultNamesAreTheCEnumerants) {
  EXPECT_EQ(vkResultName(VK_ERROR_DEVICE_LOST), "VK_ERROR_DEVICE_LOST");
  EXPECT_EQ(vkResultName(VK_SUBOPTIMAL_KHR), "VK_SUBOPTIMAL_KHR");
  EXPECT_EQ(vkResultName(VK_ERROR_OUT_OF_POOL_MEMORY), "VK_ERROR_OUT_OF_POOL_MEMORY");
  EXPECT_EQ(vkResultName(VkResult(-12345)), "unknown VkResult");
}

} // namespace vkdemo
