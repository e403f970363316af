<?xml version="1.0" encoding="UTF-8"?>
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
