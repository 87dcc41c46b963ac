<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile of fg_nodes: every participant on 127.0.0.1 only, unicast, no multicast.

  The rclpy backend points FASTDDS_DEFAULT_PROFILES_FILE here unless the user set their own.
  Discovery goes to the unicast peer 127.0.0.1 (participant indices 0..99 of the domain),
  the ports a Cyclone DDS participant configured with configs' loopback XML uses too, so
  rclpy nodes (rmw_fastrtps_cpp) and dds-backend nodes (Cyclone DDS) find each other.
  Shared memory stays available between processes of this machine.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fg_loopback_udpv4</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>100</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>fg_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="fg_loopback" is_default_profile="true">
      <rtps>
        <propertiesPolicy>
          <properties>
            <!-- no XTypes type objects on the wire: Cyclone DDS cannot read Fast DDS' type
                 object of rmw_dds_common/ParticipantEntitiesInfo (its sequences of structs),
                 and without a match on ros_discovery_info neither side sees the other's
                 nodes; the endpoints match on type names as rmw does -->
            <property>
              <name>fastdds.type_propagation</name>
              <value>disabled</value>
            </property>
          </properties>
        </propertiesPolicy>
        <userTransports>
          <transport_id>fg_loopback_udpv4</transport_id>
          <transport_id>fg_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
    <!-- reliable writers announce what they hold every 100 ms (Fast DDS: 3 s), so a reader
         that joins late (a CLI, a Cyclone DDS peer) gets the node graph and latched
         topics at once; on loopback the extra heartbeats cost nothing that matters -->
    <data_writer profile_name="fg_loopback_writer" is_default_profile="true">
      <times>
        <initial_heartbeat_delay><sec>0</sec><nanosec>10000000</nanosec></initial_heartbeat_delay>
        <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
