<?xml version="1.0" encoding="UTF-8"?>
<!--
  Foresight's default DDS transport: shared memory plus UDPv4 bound to 127.0.0.1 only.
  ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST limits discovery but not binding (the rmw then opens
  sockets on 0.0.0.0 and on the external address as well); with this profile every socket is on
  loopback. scripts/env.sh names it in FASTRTPS_DEFAULT_PROFILES_FILE (the Fast DDS 2.x name) and
  leaves ROS_AUTOMATIC_DISCOVERY_RANGE unset, which this profile needs. For projection workers on
  other hosts: FORESIGHT_DDS=network before sourcing scripts/env.sh (README, "Workers on other hosts").
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>foresight_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>foresight_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="foresight_loopback" is_default_profile="true">
    <rtps>
      <!--
        A participant that dies without a word (SIGKILL) stays in every graph until its lease
        expires: Fast DDS's defaults, written out because foresight_ros.cli.action_client.LOST_BOUND
        (a client learns that its goal's executive died) rests on them. Shorter would tighten that
        bound, but a process stopped or starved for longer than the lease (the tests hang workers
        with SIGSTOP) would drop out of every graph and be matched afresh when it goes on.
      -->
      <builtin>
        <discovery_config>
          <leaseDuration><sec>20</sec></leaseDuration>
          <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
        </discovery_config>
      </builtin>
      <userTransports>
        <transport_id>foresight_shm</transport_id>
        <transport_id>foresight_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
