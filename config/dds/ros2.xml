<?xml version="1.0" encoding="UTF-8" ?>
<!-- engram-ros2-bridge's ROS 2 side: UDPv4 only, so that any DDS
     implementation a robot's ROS 2 stack uses (Fast DDS, Cyclone DDS,
     Connext) can match it, with buffers for camera images. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>engram_ros2_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="engram_ros2">
      <rtps>
        <userTransports>
          <transport_id>engram_ros2_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
