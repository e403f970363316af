"""The DDS profile of the recorder's process: shared memory with a 30 s health check of its port.

Every node reads the shipped Fast DDS profile ``config/fastdds_localhost.xml`` (UDP on 127.0.0.1
plus shared memory; ``scripts/env.sh`` and the tests point ``FASTDDS_DEFAULT_PROFILES_FILE`` at
it). The recorder's process takes its sibling ``fastdds_localhost_recorder.xml``, the same text
with one setting more: ``healthy_check_timeout_ms`` 30,000 instead of 1,000. Why:

- Fast DDS's shared-memory watchdog (``SharedMemGlobal.hpp``, 3.2) declares a port dead once a
  listener on it has not moved for the port's ``healthy_check_timeout_ms``. A recorder stopped
  for seconds (SIGSTOP in the tests; a stalled disk, a swapped-out process) was declared dead
  after 1 s, and writers and reader then regenerated the port (unlink, create again by name).
  Sometimes a writer of the simulator was left pushing into an unlinked segment that nobody
  read: the recorder received nothing more from the simulator, not even the run's end, while the
  other nodes' messages still arrived (about one full test run in four, docs/reliability.md).
- The timeout is stored in the port by the process that creates it, normally the listener: so
  only the recorder's port waits 30 s, and every other node's port keeps 1 s. Not always its own:
  a segment of the recorder's port id that a live process still holds open (a writer keeps every
  port it pushed into, and port ids follow the participant's index in the domain) is reopened
  with its creator's 1 s (measured; docs/reliability.md). A global 30 s was tried in 2e9030b:
  both kill-and-restart tests failed in the one full run with it, and it went.
- Stops shorter than that are repaired by the reliable protocol from each writer's history
  (``qos.LOCKSTEP_DEPTH`` ticks); what is older is a gap the recorder sees in the stamps and
  writes down as a gap record. A stop beyond about 30 s may still meet the fault.

The recorder over UDP only was tried instead (27a2d4b) and taken back: one launcher run's bag
then held nothing at all from three of the five other nodes.

A user's own profile (``FASTDDS_DEFAULT_PROFILES_FILE`` naming another file) is left alone.
"""

from __future__ import annotations

import os
from pathlib import Path

PROFILES_ENV = "FASTDDS_DEFAULT_PROFILES_FILE"
SHIPPED_PROFILE = "fastdds_localhost.xml"
RECORDER_PROFILE = "fastdds_localhost_recorder.xml"
#: the recorder's shared-memory port health check, ms (Fast DDS's default, the other nodes': 1000)
RECORDER_SHM_HEALTH_CHECK_MS = 30_000


def use_recorder_profile(environ: dict[str, str] | None = None) -> Path | None:
    """Point ``FASTDDS_DEFAULT_PROFILES_FILE`` of this process (or of ``environ``) from the
    shipped profile to the recorder's sibling, before ``rclpy.init`` creates the participant.
    Returns the profile now in force, or None where nothing was changed (another profile, none
    set, or the sibling missing)."""
    env = os.environ if environ is None else environ
    current = env.get(PROFILES_ENV, "")
    if not current or Path(current).name != SHIPPED_PROFILE:
        return None
    sibling = Path(current).with_name(RECORDER_PROFILE)
    if not sibling.is_file():
        return None
    env[PROFILES_ENV] = str(sibling)
    return sibling


def recorder_profile_in_force(environ: dict[str, str] | None = None) -> bool:
    """Whether this process (or ``environ``) reads the recorder's profile."""
    env = os.environ if environ is None else environ
    return Path(env.get(PROFILES_ENV, "")).name == RECORDER_PROFILE
