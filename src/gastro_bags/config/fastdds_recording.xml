<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS transports for a graph that is recorded at high rates (gastro_bags README, "The
  recorder at 20k msg/s"): export FASTRTPS_DEFAULT_PROFILES_FILE=<this file> for every node of
  the graph, the recorder included, before starting them.

  Why: on one host the samples go through shared memory. Each participant writes its samples
  into a segment of its own (default 512 KiB) and hands a descriptor to each reader's port
  (default 512 descriptors). A recorder whose receive thread is not scheduled for a while (a
  loaded machine) leaves both full, and the middleware then drops samples: 2-7 % of a 200 Hz
  graph's 4,800 msg/s on this 2-core machine at load 6-11, 7-50 % with 20k msg/s beside it.
  16 MiB segments and 16384-deep ports hold ~0.7 s of 24k msg/s (8 MiB / 8192 still lost
  0.8 % in one run of two). UDPv4 stays for discovery and for other hosts. A process that sets
  FASTDDS_BUILTIN_TRANSPORTS or its own profile file keeps its own transports.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>gastro_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <port_queue_capacity>16384</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>gastro_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="gastro_recording" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>gastro_shm</transport_id>
          <transport_id>gastro_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
