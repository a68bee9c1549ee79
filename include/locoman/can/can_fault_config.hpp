#pragma once
/// @file
/// Strict YAML loading of VirtualCanBus fault injection (CanEndpointFaults),
/// for scenario and mission files. Header-only so the can library keeps
/// depending on core alone; the caller links locoman_config.
///
/// Schema (every key optional; an absent key means "off"):
///
///     tx:                       # frames the endpoint sends
///       match_id: 0x000         # only this ID (absent: all IDs)
///       drop_every_n: 10
///       drop_ticks: [1000, 1200]    # half-open tick window [from, until)
///       drop_probability: 0.05      # needs an explicit seed
///       seed: 42
///       delay_ticks: 2
///       corrupt: {every_n: 3, byte: 7, xor: 0xFF}
///       duplicate_every_n: 4
///       silent_ticks: [2000, 2100]
///     rx: { same keys }         # frames delivered to the endpoint
///     bus_off_ticks: [3000, 3500]
///
/// Unknown keys are errors (the caller's finish() on the root node reports them).

#include <cmath>
#include <string>

#include "locoman/can/virtual_can_bus.hpp"
#include "locoman/config/config_node.hpp"

namespace locoman {

namespace detail {

/// A [from, until) tick window from a two-element list of whole numbers.
inline void loadTickWindow(const ConfigNode& n, const std::string& key, std::uint64_t& from, std::uint64_t& until) {
  if (!n.has(key)) return;
  const auto v = n.getDoubleList(key, 2, 0.0, 1e15);
  if (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1])) n.fail(key, "tick window bounds must be whole numbers");
  if (v[1] <= v[0]) n.fail(key, "tick window [from, until) must have until > from");
  from = static_cast<std::uint64_t>(v[0]);
  until = static_cast<std::uint64_t>(v[1]);
}

inline CanDirectionFaults loadCanDirectionFaults(const ConfigNode& n) {
  CanDirectionFaults d;
  constexpr int kMaxN = 1000000000;
  if (n.has("match_id")) {
    d.match_all_ids = false;
    d.match_id = static_cast<std::uint32_t>(n.getInt("match_id", 0, static_cast<int>(CanFrame::kExtendedMask)));
  }
  d.drop_every_n = static_cast<std::uint32_t>(n.getInt("drop_every_n", 1, kMaxN, 0));
  loadTickWindow(n, "drop_ticks", d.drop_from_tick, d.drop_until_tick);
  if (n.has("drop_probability")) {
    d.drop_probability = n.getDouble("drop_probability", 0.0, 1.0);
    if (!n.has("seed")) n.fail("drop_probability", "a random drop needs an explicit 'seed'");
  }
  if (n.has("seed")) {
    if (!n.has("drop_probability")) n.fail("seed", "'seed' is only used with 'drop_probability'");
    d.seed = static_cast<std::uint64_t>(n.getInt("seed", 0, 2147483647));
  }
  d.delay_ticks = static_cast<std::uint32_t>(n.getInt("delay_ticks", 1, kMaxN, 0));
  if (n.has("corrupt")) {
    const ConfigNode c = n.child("corrupt");
    d.corrupt_every_n = static_cast<std::uint32_t>(c.getInt("every_n", 1, kMaxN));
    d.corrupt_byte = static_cast<std::uint8_t>(c.getInt("byte", 0, 7));
    d.corrupt_xor = static_cast<std::uint8_t>(c.getInt("xor", 1, 255, 0xFF));
  }
  d.duplicate_every_n = static_cast<std::uint32_t>(n.getInt("duplicate_every_n", 1, kMaxN, 0));
  loadTickWindow(n, "silent_ticks", d.silent_from_tick, d.silent_until_tick);
  return d;
}

}  // namespace detail

/// Reads one endpoint's faults from a mapping node (see the file comment).
/// Throws Error naming file:line:key for bad values.
inline CanEndpointFaults loadCanEndpointFaults(const ConfigNode& n) {
  if (!n.isMap()) n.fail("", "expected a mapping of CAN faults");
  CanEndpointFaults f;
  if (n.has("tx")) f.tx = detail::loadCanDirectionFaults(n.child("tx"));
  if (n.has("rx")) f.rx = detail::loadCanDirectionFaults(n.child("rx"));
  detail::loadTickWindow(n, "bus_off_ticks", f.bus_off_from_tick, f.bus_off_until_tick);
  return f;
}

}  // namespace locoman
