# CAN faults on the arm bus during the default mission (docs/robustness.md,
# docs/faults.md): frames lost both ways (commands and replies, each with the
# given probability; the drop generators' seeds are fixed, so the delay and
# bus-off axes meet the same drop pattern), commands delayed, and a bus-off of the
# controller's interface while the box is carried (the default mission's carry
# runs from about tick 6400 to 16200). Every run must end in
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
      - {label: "0.01", set: [faults.arm_bus.controller.tx.drop_probability=0.01, faults.arm_bus.controller.tx.seed=1, faults.arm_bus.controller.rx.drop_probability=0.01, faults.arm_bus.controller.rx.seed=2]}
      - {label: "0.05", set: [faults.arm_bus.controller.tx.drop_probability=0.05, faults.arm_bus.controller.tx.seed=1, faults.arm_bus.controller.rx.drop_probability=0.05, faults.arm_bus.controller.rx.seed=2]}
      - {label: "0.2", set: [faults.arm_bus.controller.tx.drop_probability=0.2, faults.arm_bus.controller.tx.seed=1, faults.arm_bus.controller.rx.drop_probability=0.2, faults.arm_bus.controller.rx.seed=2]}
  - name: delay_ticks
    sets:
      - {label: "0", set: []}
      - {label: "1", set: [faults.arm_bus.controller.tx.delay_ticks=1]}
      - {label: "3", set: [faults.arm_bus.controller.tx.delay_ticks=3]}
  - name: bus_off_ms
    sets:
      - {label: "0", set: []}
      - {label: "20", set: ["faults.arm_bus.controller.bus_off_ticks=[8000, 8020]"]}
      - {label: "200", set: ["faults.arm_bus.controller.bus_off_ticks=[8000, 8200]"]}
      - {label: "2000", set: ["faults.arm_bus.controller.bus_off_ticks=[8000, 10000]"]}
