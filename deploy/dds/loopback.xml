<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on loopback only: interface lo, no multicast, unicast discovery to 127.0.0.1.
     Every test and the demo run with CYCLONEDDS_URI pointing here, so no DDS traffic (discovery
     included) ever leaves the machine. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- Unicast discovery probes the ports of participant indices 0..N on each peer: room for
           every process of a mission plus tests and tools such as ddsperf. -->
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
