<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of the recorder (walker_ros/ros/transport.py selects it in the recorder's
     process when FASTDDS_DEFAULT_PROFILES_FILE names fastdds_localhost.xml): the same as that
     profile but without shared memory - UDPv4 whitelisted to 127.0.0.1 only, no builtin
     transports. A reader stopped for more than a second is declared dead by shared memory's
     watchdog, and the port regeneration that follows cut the recorder off from the simulator for
     the rest of a run (docs/reliability.md); over UDP the reliable protocol repairs what a
     stopped reader missed from the writer's history. -->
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
    </transport_descriptors>
    <participant profile_name="walker_localhost_udp" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>walker_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <data_writer profile_name="walker_writer" is_default_profile="true">
      <times>
        <heartbeat_period>
          <nanosec>20000000</nanosec>
        </heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
