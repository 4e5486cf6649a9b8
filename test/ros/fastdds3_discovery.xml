<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 3 (Kilted) version of fastdds_discovery.xml (Fast DDS 2: Humble, Jazzy): the same
  settings; Fast DDS 3 names the writer times in snake_case.  test/ros/ros_harness.py points
  FASTDDS_DEFAULT_PROFILES_FILE here on Kilted unless a profile file is set already.
  With discovery limited to localhost (unicast), a participant that misses another one's initial announcements only
  discovers it at the next periodic announcement, 3 s later by default; these settings make
  discovery take well under a second, so the tests do not wait for it.  Likewise a reliable
  sample that a busy subscriber could not accept is sent again at the writer's next heartbeat
  (3 s by default): 0.1 s here, so a recorder stopped right after a run still gets it.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="compass_walker_tests" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>10</count>
            <period><sec>0</sec><nanosec>50000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="compass_walker_tests_writer" is_default_profile="true">
    <times>
      <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
    </times>
  </data_writer>
</profiles>
