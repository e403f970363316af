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
  </profiles>
</dds>
