#include "sim/can_arm_plant.hpp"

#include <cmath>

#include "locoman/core/error.hpp"

namespace locoman::sim {

MotorModel CanArmPlant::withIds(const MotorModel& model, const ActuatorConfig& actuator) {
  MotorModel m = model;
  m.actuator = actuator;
  return m;
}

CanArmPlant::CanArmPlant(const MotorModel& model, const ActuatorConfig& actuator, double dt_s)
    : bus_(VirtualCanBus::Options{}), motor_(withIds(model, actuator)), dt_s_(dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) throw Error("CanArmPlant: dt_s must be a positive number");
}

void CanArmPlant::setCycleFaults(std::size_t endpoint, const CanEndpointFaults& cycle_faults) {
  CanEndpointFaults f = cycle_faults;
  for (CanDirectionFaults* d : {&f.tx, &f.rx}) {
    d->drop_from_tick *= kBusTicksPerTick;
    d->drop_until_tick *= kBusTicksPerTick;
    d->silent_from_tick *= kBusTicksPerTick;
    d->silent_until_tick *= kBusTicksPerTick;
    d->delay_ticks *= static_cast<std::uint32_t>(kBusTicksPerTick);
  }
  f.bus_off_from_tick *= kBusTicksPerTick;
  f.bus_off_until_tick *= kBusTicksPerTick;
  bus_.setFaults(endpoint, f);
}

void CanArmPlant::advanceTo(std::uint64_t bus_tick) {
  while (bus_.tick() < bus_tick) bus_.advance();
}

void CanArmPlant::onControllerFrames(std::uint64_t tick, const CanFrameList& tx) {
  advanceTo(busTick(tick));
  auto& ep = bus_.endpoint(kControllerEndpoint);
  for (const CanFrame& f : tx)
    if (ep.send(f) != CanSendResult::kOk) ++send_failures_;
}

double CanArmPlant::jointTorque(std::uint64_t tick, double q_rad, double qd_radps) {
  advanceTo(busTick(tick) + 1);
  const std::uint64_t now_us = tick * 1000u;
  motor_.sense(q_rad, qd_radps);
  auto& ep = bus_.endpoint(kMotorEndpoint);
  CanFrame f, reply;
  while (ep.receive(f))
    if (motor_.onFrame(now_us, f, reply)) ep.send(reply);
  return motor_.update(now_us, q_rad, qd_radps, dt_s_);
}

void CanArmPlant::collectReplies(std::uint64_t tick, CanFrameList& rx) {
  advanceTo(busTick(tick));
  auto& ep = bus_.endpoint(kControllerEndpoint);
  const bool bus_off = ep.state() == CanBusState::kBusOff;
  if (bus_off && !reported_bus_off_) {
    CanFrame e;
    e.error = true;
    e.id = kBusOffErrorId;
    e.dlc = 8;
    if (!rx.push_back(e)) ++rx_overflow_;
  }
  reported_bus_off_ = bus_off;
  CanFrame f;
  while (ep.receive(f))
    if (!rx.push_back(f)) ++rx_overflow_;
}

CanArmPlant::State CanArmPlant::saveState() const {
  State s;
  s.bus = bus_.saveState();
  s.motor = motor_.saveState();
  s.reported_bus_off = reported_bus_off_;
  s.send_failures = send_failures_;
  s.rx_overflow = rx_overflow_;
  return s;
}

void CanArmPlant::restoreState(const State& s) {
  // The motor check cannot fail after the bus has changed: restore a copy first.
  const SimMotor::State motor_before = motor_.saveState();
  motor_.restoreState(s.motor);
  try {
    bus_.restoreState(s.bus);
  } catch (...) {
    motor_.restoreState(motor_before);
    throw;
  }
  reported_bus_off_ = s.reported_bus_off;
  send_failures_ = s.send_failures;
  rx_overflow_ = s.rx_overflow;
}

std::uint64_t CanArmPlant::stateHash() const { return hashState(saveState()); }

std::uint64_t hashState(const CanArmPlant::State& s) {
  std::uint64_t h = kFnvOffsetBasis;
  for (std::uint64_t v : {hashState(s.bus), hashState(s.motor), static_cast<std::uint64_t>(s.reported_bus_off),
                          s.send_failures, s.rx_overflow})
    fnv1a64(h, &v, sizeof v);
  return h;
}

}  // namespace locoman::sim
