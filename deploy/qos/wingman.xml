<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Wingman QoS profiles for Fast DDS 2.9 (the only place QoS is set; code only names a profile).
  Loaded by the transport with load_XML_profiles_file() from transport.qos_file, or from
  $FASTRTPS_DEFAULT_PROFILES_FILE. Fast DDS 2.9 silently drops a whole profile that contains an
  element it does not know: tests/transport/qos_profile_test.cpp checks that every value applies.

  Measured here (Fast DDS 2.9.1): untuned RELIABLE + KEEP_ALL carries 1-2 thousand samples/s; batches
  of ~64 transitions per sample, a larger shared-memory port queue and segment, a 10 ms heartbeat
  period and DYNAMIC_REUSABLE history memory carry about a million transitions/s with nothing lost,
  and keep a writer near 60 MB instead of 480 MB for preallocated KEEP_ALL history.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- One host: samples go through shared memory; UDP only carries discovery. The segment
           holds what the learner (or a dashboard) sends, mostly weights; every worker maps it
           and, as the learner's writes move through it, touches more of its pages: with 16 MB a
           worker's RSS grew to 47.8 MB at N = 32, with 4 MB to 35.7 (2026-12-13); with 1 MB a
           worker maps 1.3 MB of it instead of 2.7 after 30 s (2026-12-14). The default
           networks' weights are 20-90 KB; larger samples go in 64 KB fragments: 4.3 MB weights
           (hidden 1024,1024) still reached both workers through this 1 MB segment.
           healthy_check_timeout_ms: every process that has a shared-memory port open (the
           workers, for the learner's) declares it dead when the owner's listening thread did
           not wake within this time (it wakes every third of it), and the port is then removed
           and created again while the others still hold it. With Fast DDS's default of 1000 ms, a
           learner that gets no CPU for a second or two on a loaded machine loses its ports so,
           and once in a while a worker goes on writing into a port nobody reads any more, for
           good (docs/reliability.md, "A PPO launch that stalled"). 10 s is far above the
           freezes of a loaded machine; it costs a wait of at most a third of it when a port is
           first opened. -->
      <transport_descriptor>
        <transport_id>wingman_shm_transport</transport_id>
        <type>SHM</type>
        <segment_size>1048576</segment_size>
        <port_queue_capacity>8192</port_queue_capacity>
        <healthy_check_timeout_ms>10000</healthy_check_timeout_ms>
      </transport_descriptor>
      <!-- A worker only sends transitions (about 7 KB per 64-transition sample; samples larger
           than 64 KB, such as rollout segments, go in 64 KB fragments) and reads the weights from
           the learner's segment. Every page of its segment ends up in its RSS: 1 MB carried as
           much as 2 MB in the transport-only benchmark (2026-12-13). -->
      <transport_descriptor>
        <transport_id>wingman_shm_worker_transport</transport_id>
        <type>SHM</type>
        <segment_size>1048576</segment_size>
        <!-- The same for the worker's ports, which the learner writes the weights into: a
             worker at nice 19 can wait seconds for the CPU. -->
        <healthy_check_timeout_ms>10000</healthy_check_timeout_ms>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>wingman_udp_transport</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Default for every process on one host (learner, workers, dashboard). -->
    <participant profile_name="wingman_shm">
      <rtps>
        <name>wingman</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>wingman_shm_transport</transport_id>
          <transport_id>wingman_udp_transport</transport_id>
        </userTransports>
      </rtps>
    </participant>

    <!-- Workers: samples through shared memory as above, but discovery such that a worker
         learns of the learner and the dashboard only, never of the other workers (it talks to
         no other worker). With the default SIMPLE discovery every worker kept a proxy of every
         other worker's participant and endpoints and mapped its shared-memory segment and
         ports: 34 MB RSS per worker at N = 1, 66 MB at N = 32 (2026-12-13). Here a worker
         - listens for announcements on the multicast group (UDP), where the learner and the
           dashboard (wingman_shm: default locators) announce themselves;
         - announces itself to no one at first (the initial peer is a port no participant uses,
           7399 below domain 0's 7400; an empty list would mean the multicast group), then
           directly to the participants it discovered, which answer on its unicast metatraffic
           locator (UDP on loopback). Other workers never hear of it.
         A worker starts within one learner announcement period (3 s) of being ready.
         tests/transport/worker_discovery_dds_test.cpp checks it. -->
    <participant profile_name="wingman_shm_worker">
      <rtps>
        <name>wingman_worker</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>wingman_shm_worker_transport</transport_id>
          <transport_id>wingman_udp_transport</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <metatrafficMulticastLocatorList>
            <locator>
              <udpv4>
                <address>239.255.0.1</address>
              </udpv4>
            </locator>
          </metatrafficMulticastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
                <port>7399</port>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- Across hosts without multicast: UDP only, discovery through unicast initial peers.
         Add one locator per host (or use the Discovery Server profile below). -->
    <participant profile_name="wingman_udp">
      <rtps>
        <name>wingman</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>wingman_udp_transport</transport_id>
        </userTransports>
        <builtin>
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

    <!-- Across hosts with the Fast DDS Discovery Server (`fastdds discovery -i 0 -l IP -p 11811`):
         fewer discovery threads and packets. ROS_DISCOVERY_SERVER=IP:11811 overrides the address. -->
    <participant profile_name="wingman_discovery_client">
      <rtps>
        <name>wingman</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>wingman_udp_transport</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Transitions (worker -> learner): reliable, bounded KEEP_ALL history (back-pressure, no loss).
         The bounds are small on purpose: what waits in these queues was acted with old weights
         (policy lag); 256 + 16 per worker samples of 256 transitions (65,536 + 4,096 per worker
         transitions, as many as 1024 + 64 samples of 64 did) keep it well under a second of
         learner consumption while still pipelining enough for a million transitions/s.
         Samples of 256 transitions (about 31 KB): every sample costs the learner's receive
         thread dozens of system calls in Debian's Fast DDS 2.9 (built with assertions:
         WriterProxy calls gettid for each), and a system call costs 1.45 us on this machine
         (page-table isolation). 8 workers carried 0.89 M transitions/s in samples of 64 and
         1.21 M in samples of 256 (2026-12-14). What a worker has in flight must fit its 1 MB
         shared-memory segment: 16 x 31 KB do; 64 x 31 KB, or 128 x 7.9 KB, did not, and
         throughput fell twenty-fold. -->
    <data_writer profile_name="wingman_transitions_writer">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>16</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>16</max_samples_per_instance>
          <allocated_samples>4</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>1</sec>
            <nanosec>0</nanosec>
          </max_blocking_time>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <!-- The learner's readers free each payload once it is taken (DYNAMIC): DYNAMIC_REUSABLE kept
         every payload at the largest size it ever held, so a rogue's 4 MB samples, refused, still
         cost the learner +112 to +525 MB for good. Transport-only throughput was the same within
         noise (0.90-0.95 vs 0.93-1.01 M transitions/s, alternated runs). -->
    <data_reader profile_name="wingman_transitions_reader">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
    </data_reader>

    <!-- Rollout segments (on-policy workers -> learner): reliable KEEP_ALL like the transitions,
         with shorter histories since one segment is T x E steps (128 x 16 is about 1 MB with the
         sensing observation) and an on-policy learner needs only the current version's.
         TRANSIENT_LOCAL: a learner restarted (with resume) gets the last segments each worker
         wrote before its reader matched. Without it a PPO worker that took the new learner's
         first weights and wrote its one segment of that version before the match lost it, then
         waited for a version the learner, waiting for that segment, never made. -->
    <data_writer profile_name="wingman_segments_writer">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>4</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>1</sec>
            <nanosec>0</nanosec>
          </max_blocking_time>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="wingman_segments_reader">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
    </data_reader>

    <!-- Weights (learner -> workers): the latest only, and late joiners get it (TRANSIENT_LOCAL).
         BEST_EFFORT lost large samples here. -->
    <data_writer profile_name="wingman_weights_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="wingman_weights_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Episode summaries (worker -> learner, dashboard): reliable, bounded KEEP_ALL. -->
    <data_writer profile_name="wingman_episodes_writer">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1024</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>1</sec>
            <nanosec>0</nanosec>
          </max_blocking_time>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="wingman_episodes_reader">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8192</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Worker heartbeats and learner metrics: the latest few matter, old ones are stale. -->
    <data_writer profile_name="wingman_status_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="wingman_status_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
