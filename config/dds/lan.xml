<?xml version="1.0" encoding="UTF-8" ?>
<!-- engram: robot components on the robot, engram-console on an operator's
     laptop on the same LAN. Same user SHM transport as local.xml for the
     processes on one host (frames never leave the robot's SHM unless a
     remote reader asks for them), plus UDPv4 on every interface for the
     other host. Multicast discovery must work on the LAN; where it does
     not (some Wi-Fi), add the other host to <initialPeersList>.
     Use: ENGRAM_DDS_PROFILE=config/dds/lan.xml on both machines. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>engram_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <port_queue_capacity>512</port_queue_capacity>
        <maxMessageSize>4194304</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>engram_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="engram_local" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>engram_shm</transport_id>
          <transport_id>engram_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <!-- Short-lived tools (engram-console): UDP only. A tool that writes a
         sample and exits removes its shared-memory segment while a reader's
         SHM listener may still hold a descriptor into it; Fast DDS 2.9.1's
         listener then retries opening the removed segment without end, at
         100% CPU (seen here at SCHED_FIFO, where it starved the machine). -->
    <participant profile_name="engram_tool">
      <rtps>
        <userTransports>
          <transport_id>engram_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
