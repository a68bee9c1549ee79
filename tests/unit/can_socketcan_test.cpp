// SocketCanBus set-up errors that can be checked on any kernel. The traffic
// tests need a real vcan and live in tests/hil/socketcan_test.cpp.

#include <gtest/gtest.h>

#include <string>

#include "locoman/can/socketcan_bus.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

std::string openError(const SocketCanOptions& o) {
  try {
    SocketCanBus bus(o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SocketCanBus, ClearErrorWithoutKernelCanOrInterface) {
  SocketCanOptions o;
  o.interface = "locomannocan0";
  const std::string msg = openError(o);
  ASSERT_FALSE(msg.empty()) << "opening a missing interface must fail";
  EXPECT_NE(msg.find("'locomannocan0'"), std::string::npos) << msg;
  std::string why;
  if (!SocketCanBus::kernelHasCan(&why)) {
    // This machine kind: CONFIG_CAN is not set.
    EXPECT_NE(msg.find("kernel has no CAN support"), std::string::npos) << msg;
    EXPECT_NE(why.find("kernel has no CAN support"), std::string::npos) << why;
  } else {
    EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
  }
}

TEST(SocketCanBus, InterfaceQueriesReportMissingInterfaces) {
  std::string why;
  EXPECT_FALSE(SocketCanBus::interfaceUp("locomannocan0", &why));
  EXPECT_NE(why.find("does not exist"), std::string::npos) << why;
  EXPECT_FALSE(SocketCanBus::interfaceUp("", &why));
  EXPECT_NE(why.find("invalid CAN interface name"), std::string::npos) << why;
  EXPECT_FALSE(SocketCanBus::interfaceUp("name_longer_than_15", &why));
}

TEST(SocketCanBus, RejectsFiltersThatDoNotFitTheIdFormat) {
  SocketCanOptions o;
  o.interface = "vcan0";
  o.filters.push_back(CanIdFilter::exact(0x800));
  EXPECT_NE(openError(o).find("does not fit 11 bits"), std::string::npos);
  o.filters = {CanIdFilter::withMask(0x20000000, 0x1FFFFFFF, true)};
  EXPECT_NE(openError(o).find("does not fit 29 bits"), std::string::npos);
  const CanIdFilter f = CanIdFilter::exact(0x141);
  EXPECT_EQ(f.id, 0x141u);
  EXPECT_EQ(f.mask, 0x7FFu);
  EXPECT_FALSE(f.extended);
}

}  // namespace
}  // namespace locoman
