<?xml version="1.0" encoding="UTF-8" ?>
<!--
  hubo_ws DDS configuration (Fast DDS 2.14, rmw_fastrtps_cpp of ROS 2 Jazzy): the one profile
  every process of the suite loads, through FASTRTPS_DEFAULT_PROFILES_FILE together with
  ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT (under LOCALHOST rmw_fastrtps replaces a
  profile's transports by its own shared memory + UDPv4). hubo_common.dds sets both.

  - One UDPv4 transport bound to 127.0.0.1 only, no built-in transports: no shared memory, so
    a participant joining never stalls the others' sends (Fast DDS's shared-memory port health
    check held the participant's send mutex for up to 0.37 s per join, docs/benchmarks.md),
    and no packet can leave loopback.
  - Discovery by unicast only: this participant listens on 127.0.0.1 (that locator also keeps
    Fast DDS from creating its multicast discovery locator) and announces itself to 127.0.0.1,
    to the well-known ports of participant ids 0..31 (maxInitialPeersRange, as rmw_fastrtps
    uses under LOCALHOST).
  A stock ROS 2 process with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST announces itself to the
  same ports, so `ros2 topic echo` and friends find the suite and it finds them (over UDP).
  For a suite split over machines, hubo_common.dds.write_peers_profile derives a copy that
  adds the peers and the local addresses facing them (docs/distributed.md).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>hubo_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="hubo_loopback" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>hubo_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
