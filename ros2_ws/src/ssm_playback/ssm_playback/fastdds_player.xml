<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of the lockstep player only (ssm_playback.player): its writers send a
     heartbeat every 1 ms instead of every 3 s, so that subscribers acknowledge within about
     a millisecond and Publisher.wait_for_all_acked returns that soon. Everything else is
     Fast DDS's default. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="ssm_player_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>1000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
