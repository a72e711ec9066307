<?xml version="1.0" encoding="UTF-8" ?>
<!--
  flexarm's Fast DDS profile (set as FASTRTPS_DEFAULT_PROFILES_FILE by every flexarm entry
  point unless the user names a profile file; flexarm_nodes/runtime/env.py).

  Reliable writers announce what they have sent (HEARTBEAT) every 3 s by default, and their
  readers acknowledge in reply. A 500 Hz stream with a 1000-sample history then piles up
  1500 unacknowledged samples per reader between heartbeats, and the bookkeeping runs as one
  burst in the writer's process every 3 s: late control cycles at a fixed phase
  (docs/cascade.md, "Fast DDS heartbeats"). A heartbeat every 50 ms spreads that work into
  small pieces. Only the default writer timing is set; QoS still comes from the nodes.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="flexarm_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
