<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The dashboard's reader profiles (Fast DDS 2.9). BEST_EFFORT on purpose: the workers' and the
  learner's writers are RELIABLE (deploy/qos/wingman.xml), and a reliable writer keeps samples
  (and, with KEEP_ALL, blocks) until every reliable reader acknowledges them. A best-effort reader
  is matched with a reliable writer but never acknowledges, so the writer never waits for a
  dashboard: a slow, paused or killed dashboard cannot slow training. The dashboard may miss a
  sample under load; the next heartbeat or metrics record replaces it.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_reader profile_name="wingman_dashboard_episodes_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1024</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_reader profile_name="wingman_dashboard_status_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
