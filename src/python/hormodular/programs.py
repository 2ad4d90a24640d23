# SPDX-License-Identifier: GPL-3.0-or-later
"""Module programs written in Python, and the tree protocol's first step for them."""
from . import _core


class ModuleProgram:
    """The program every module runs, written in Python: subclass it and pass the class to
    :func:`simulate` or :func:`discover` (``program=MyProgram``); one instance is made per module.
    Like the C++ ones it sees only its own ports, clock and sensors.

    - ``communicate(ports, clock, sensors)``: once per communication period. ``ports["front"].input``
      holds the hormones received since the last call (clear it when read), append to
      ``ports[c].output`` (or ``ports[c].send(payload, c)``) what to send.
    - ``joint_target(clock, sensors)``: every control period, the joint target in degrees.
    - ``status()``: what the module knows, for reports: a dict with any of ``local_id``, ``role``
      (``"head"``…), ``key``, ``configuration``, ``is_head``; None while it knows nothing. The
      reports' ``discovered_step`` is the communication step it has held its key from.

    What a call is handed (ports, their hormones, clock, sensors) is a copy: kept past the call it
    stays valid and unchanged.
    """

    def communicate(self, ports, clock, sensors):
        pass

    def joint_target(self, clock, sensors):
        return 0.0

    def status(self):
        return None


def read_ping_links(ports, orientation):
    """Per connector (front, right, back, left), what the pings received tell: None, or
    (remote connector, mating rotation, the neighbour's orientation) — the tree protocol's first step."""
    return _core.read_ping_links(ports, tuple(orientation))


def local_id_of(ports, orientation):
    """The module's local ID (docs/spec.md §3.3) from the pings on its ports."""
    return _core.local_id_of_ports(ports, tuple(orientation))
