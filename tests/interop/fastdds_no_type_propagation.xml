<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS participant profile that announces no XTypes TypeInformation (like RustDDS).
     Only for the harness self-check: Cyclone DDS 11 asks Fast DDS 3 for the MINIMAL type
     object, gets the COMPLETE one back and never matches, so a Fast DDS writer that sends
     TypeInformation is never matched by a typed Cyclone reader. -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <participant profile_name="no_type_propagation" is_default_profile="true">
      <rtps>
        <propertiesPolicy>
          <properties>
            <property><name>fastdds.type_propagation</name><value>disabled</value></property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
  </profiles>
</dds>
