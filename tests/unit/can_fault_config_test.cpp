// Strict YAML loading of virtual-bus fault injection.

#include <gtest/gtest.h>

#include <string>

#include "locoman/can/can_fault_config.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

CanEndpointFaults load(const std::string& yaml) {
  const ConfigNode root = ConfigNode::loadString(yaml, "faults.yaml");
  const CanEndpointFaults f = loadCanEndpointFaults(root.child("faults"));
  root.finish();
  return f;
}

std::string errorOf(const std::string& yaml) {
  try {
    load(yaml);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CanFaultConfig, LoadsEveryField) {
  const CanEndpointFaults f = load(
      "faults:\n"
      "  tx:\n"
      "    match_id: 0x141\n"
      "    drop_every_n: 10\n"
      "    drop_ticks: [1000, 1200]\n"
      "    drop_probability: 0.25\n"
      "    seed: 42\n"
      "    delay_ticks: 2\n"
      "    corrupt: {every_n: 3, byte: 7, xor: 0x0F}\n"
      "    duplicate_every_n: 4\n"
      "    silent_ticks: [2000, 2100]\n"
      "  rx:\n"
      "    drop_every_n: 5\n"
      "  bus_off_ticks: [3000, 3500]\n");
  EXPECT_FALSE(f.tx.match_all_ids);
  EXPECT_EQ(f.tx.match_id, 0x141u);
  EXPECT_EQ(f.tx.drop_every_n, 10u);
  EXPECT_EQ(f.tx.drop_from_tick, 1000u);
  EXPECT_EQ(f.tx.drop_until_tick, 1200u);
  EXPECT_DOUBLE_EQ(f.tx.drop_probability, 0.25);
  EXPECT_EQ(f.tx.seed, 42u);
  EXPECT_EQ(f.tx.delay_ticks, 2u);
  EXPECT_EQ(f.tx.corrupt_every_n, 3u);
  EXPECT_EQ(f.tx.corrupt_byte, 7);
  EXPECT_EQ(f.tx.corrupt_xor, 0x0F);
  EXPECT_EQ(f.tx.duplicate_every_n, 4u);
  EXPECT_EQ(f.tx.silent_from_tick, 2000u);
  EXPECT_EQ(f.tx.silent_until_tick, 2100u);
  EXPECT_TRUE(f.rx.match_all_ids);
  EXPECT_EQ(f.rx.drop_every_n, 5u);
  EXPECT_EQ(f.rx.delay_ticks, 0u);
  EXPECT_EQ(f.bus_off_from_tick, 3000u);
  EXPECT_EQ(f.bus_off_until_tick, 3500u);
  // The loaded faults are accepted by the bus.
  VirtualCanBus bus;
  EXPECT_NO_THROW(bus.setFaults(0, f));
}

TEST(CanFaultConfig, EmptyMeansNoFaults) {
  const CanEndpointFaults f = load("faults: {}\n");
  EXPECT_TRUE(f.tx.match_all_ids);
  EXPECT_EQ(f.tx.drop_every_n, 0u);
  EXPECT_EQ(f.rx.delay_ticks, 0u);
  EXPECT_EQ(f.bus_off_until_tick, 0u);
}

TEST(CanFaultConfig, ErrorsNameFileLineAndKey) {
  std::string e = errorOf("faults:\n  tx:\n    drop_every_n: 0\n");
  EXPECT_NE(e.find("faults.yaml:3: key 'faults.tx.drop_every_n'"), std::string::npos) << e;
  e = errorOf("faults:\n  rx:\n    drop_probability: 0.5\n");
  EXPECT_NE(e.find("explicit 'seed'"), std::string::npos) << e;
  e = errorOf("faults:\n  rx:\n    seed: 3\n");
  EXPECT_NE(e.find("only used with"), std::string::npos) << e;
  e = errorOf("faults:\n  rx:\n    corrupt: {every_n: 1, byte: 8}\n");
  EXPECT_NE(e.find("faults.rx.corrupt.byte"), std::string::npos) << e;
  e = errorOf("faults:\n  bus_off_ticks: [10, 5]\n");
  EXPECT_NE(e.find("until > from"), std::string::npos) << e;
  e = errorOf("faults:\n  bus_off_ticks: [1.5, 5]\n");
  EXPECT_NE(e.find("whole numbers"), std::string::npos) << e;
  e = errorOf("faults:\n  tx:\n    drop_evry_n: 3\n");
  EXPECT_NE(e.find("drop_evry_n"), std::string::npos) << e;  // unknown key via finish()
  e = errorOf("faults:\n  tx:\n    drop_probability: 1.5\n    seed: 1\n");
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  e = errorOf("faults: 3\n");
  EXPECT_NE(e.find("expected a mapping"), std::string::npos) << e;
}

}  // namespace
}  // namespace locoman
