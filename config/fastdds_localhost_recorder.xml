<?xml version="1.0" encoding="UTF-8"?>
<!-- The recorder's Fast DDS profile: config/fastdds_localhost.xml with one line more, a 30 s
     health check of the recorder's own shared-memory port (walker_ros/ros/transport.py;
     test_transport.py holds the two files equal otherwise). Shared memory's watchdog declares a
     reader dead once its listener has not moved for the timeout (1 s by default); a recorder
     stopped for seconds was then sometimes cut off from the simulator for the rest of the run.
     The timeout is the port creator's, so every other node keeps 1 s.
     What follows is the shipped profile's text: -->
<!-- Fast DDS profile shipped with walker_ros: all DDS traffic stays on this machine.
     UDPv4 is whitelisted to 127.0.0.1 and shared memory is allowed; the builtin transports
     (which bind every interface and use multicast) are off. scripts/env.sh points
     FASTDDS_DEFAULT_PROFILES_FILE here. To open discovery to a network on purpose, see README. -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>walker_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>walker_shm</transport_id>
        <type>SHM</type>
        <!-- the recorder's port only: see the comment at the top -->
        <healthy_check_timeout_ms>30000</healthy_check_timeout_ms>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="walker_localhost" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>walker_udp_loopback</transport_id>
          <transport_id>walker_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <!-- Reliable writers ask for acknowledgements every 20 ms (default 3 s), so that
         wait_for_all_acked, which sim_node uses for back-pressure, returns promptly. -->
    <data_writer profile_name="walker_writer" is_default_profile="true">
      <times>
        <heartbeat_period>
          <nanosec>20000000</nanosec>
        </heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
