<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS inside uavloc's own container networks. DDS runs on the "radio" network only (the
     interface whose address is on UAVLOC_DDS_NET, a network address: host part zero), multicast
     off, unicast discovery to the peers in UAVLOC_DDS_PEERS' place: each compose file lists its
     peers with fixed addresses so discovery survives a network disconnect and reconnect. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="${UAVLOC_DDS_NET:-172.30.77.0}" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>9</MaxAutoParticipantIndex>
      <!-- A radio link may drop for tens of seconds in the field: keep remote participants (and
           the reliable writers' per-reader state) across such an outage instead of expiring them
           after Cyclone's default 10 s and rediscovering from scratch. -->
      <LeaseDuration>60 s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
