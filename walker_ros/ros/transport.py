"""Which DDS transports a process of the stack uses.

Every node reads the shipped Fast DDS profile ``config/fastdds_localhost.xml`` (UDP on
127.0.0.1 plus shared memory; ``scripts/env.sh`` and the tests point
``FASTDDS_DEFAULT_PROFILES_FILE`` at it). The recorder's process takes its sibling
``fastdds_localhost_udp.xml`` instead, UDP on 127.0.0.1 only:

- Shared memory's watchdog declares a reader's port dead once its listener has not moved for
  ``healthy_check_timeout_ms`` (1 s), and writer and reader each regenerate the port. A recorder
  stopped for seconds (SIGSTOP in the tests; a stalled disk, a swapped-out process) sometimes came
  back on a port no writer of the simulator pushed to: it received nothing more from the
  simulator, not even the run's end, while the other nodes' messages still arrived (about one
  full test run in four, docs/reliability.md).
- Over UDP the reliable protocol repairs what a stopped reader missed from the writer's history
  (``qos.LOCKSTEP_DEPTH`` ticks); what is older than that is a gap the recorder sees in the
  stamps and writes down as a gap record.
- The price is the simulator's: each of its per-tick publishes includes a UDP send to the
  recorder (three messages a tick). Measured in interleaved comparisons, the composed lockstep
  loop was a little slower and a 1 kHz realtime run had about twice the late ticks
  (docs/reliability.md; ``make bench`` shows the current lines).

A user's own profile (``FASTDDS_DEFAULT_PROFILES_FILE`` naming another file) is left alone.
"""

from __future__ import annotations

import os
from pathlib import Path

PROFILES_ENV = "FASTDDS_DEFAULT_PROFILES_FILE"
SHIPPED_PROFILE = "fastdds_localhost.xml"
UDP_PROFILE = "fastdds_localhost_udp.xml"


def use_udp_only(environ: dict[str, str] | None = None) -> Path | None:
    """Point ``FASTDDS_DEFAULT_PROFILES_FILE`` of this process (or of ``environ``) from the
    shipped profile to its UDP-only sibling, before ``rclpy.init`` creates the participant.
    Returns the profile now in force, or None where nothing was changed (another profile, none
    set, or the sibling missing)."""
    env = os.environ if environ is None else environ
    current = env.get(PROFILES_ENV, "")
    if not current or Path(current).name != SHIPPED_PROFILE:
        return None
    udp = Path(current).with_name(UDP_PROFILE)
    if not udp.is_file():
        return None
    env[PROFILES_ENV] = str(udp)
    return udp
