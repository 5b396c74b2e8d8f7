"""The battery: charge falls with distance driven and rises only while Charge runs at the dock.

Distance, not time, drains it, so a tree's route choice decides whether the
robot arrives: a detour costs charge, and a robot that sets off too low stops
where the battery runs out (its motion fails with "battery empty"). The
``battery_drain_spike`` fault multiplies the drain once a given distance has
been driven.
"""

from __future__ import annotations


class Battery:
    def __init__(self, level: float, drain_per_m: float, charge_per_s: float, spike_factor: float = 1.0,
                 spike_after_m: float = 0.0):
        self.level = float(level)
        self.drain_per_m = drain_per_m
        self.charge_per_s = charge_per_s
        self.spike_factor = spike_factor
        self.spike_after_m = spike_after_m
        self.odometer = 0.0

    @property
    def empty(self) -> bool:
        return self.level <= 0.0

    @property
    def full(self) -> bool:
        return self.level >= 1.0

    def drive(self, metres: float) -> None:
        if metres <= 0:
            return
        factor = self.spike_factor if self.odometer >= self.spike_after_m else 1.0
        self.odometer += metres
        self.level = max(0.0, self.level - metres * self.drain_per_m * factor)

    def charge(self, seconds: float) -> None:
        self.level = min(1.0, self.level + seconds * self.charge_per_s)
