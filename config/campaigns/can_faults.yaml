# CAN faults on the arm bus during the default mission (docs/robustness.md,
# docs/faults.md): frames lost both ways (commands and replies, each with the
# given probability, seeded per point), commands delayed, and a bus-off of the
# controller's interface while the box is carried. Every run must end in
# success or in the documented safe stop (an arm fault latched: the mission's
# safe stop stand still, the arm damped), never in a fall or a crash.
# Ticks are the 1 ms cycle's. 4 x 3 x 4 points, locomanip: 48 runs.
name: can_faults
description: the default mission with the arm bus dropping, delaying and going bus-off
mission: config/missions/default.yaml
controllers: [locomanip]
axes:
  - name: drop
    sets:
      - {label: "0", set: []}
      - {label: "0.01", set: [faults.arm_bus.controller.tx.drop_probability=0.01, faults.arm_bus.controller.rx.drop_probability=0.01]}
      - {label: "0.05", set: [faults.arm_bus.controller.tx.drop_probability=0.05, faults.arm_bus.controller.rx.drop_probability=0.05]}
      - {label: "0.2", set: [faults.arm_bus.controller.tx.drop_probability=0.2, faults.arm_bus.controller.rx.drop_probability=0.2]}
  - name: delay_ticks
    path: faults.arm_bus.controller.tx.delay_ticks
    values: [0, 1, 3]
  - name: bus_off_ms
    sets:
      - {label: "0", set: []}
      - {label: "20", set: ["faults.arm_bus.controller.bus_off_ticks=[4000, 4020]"]}
      - {label: "200", set: ["faults.arm_bus.controller.bus_off_ticks=[4000, 4200]"]}
      - {label: "2000", set: ["faults.arm_bus.controller.bus_off_ticks=[4000, 6000]"]}
seed:
  base: 5
  paths: [faults.arm_bus.controller.tx.seed, faults.arm_bus.controller.rx.seed]
