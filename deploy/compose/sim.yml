# The simulated field as containers: two "hosts" modelled by networks, joined by a radio link.
#   drone network:   field-sim (the simulated autopilot + UWB tag), gateway-mavlink, gateway-uwb
#   station network: survey, two localizer shards, dashboard, recorder
#   radio network:   every DDS participant; DDS runs here only (deploy/compose/dds/container.xml),
#                    with fixed addresses and unicast discovery, so `docker network disconnect` of
#                    a drone container from "radio" is the radio link going down.
# The simulated tag's pseudo-terminal is bridged from field-sim to gateway-uwb over TCP with socat
# (as ser2net does for a remote serial port). Images: `deploy/uavloc images`.
#
#   UAVLOC_OUT=/tmp/out docker-compose -f deploy/compose/sim.yml up
# writes the final report to $UAVLOC_OUT/report.json (default ./out next to this file) and the
# recording of every topic to $UAVLOC_OUT/uavloc-<UTC start>.uavlog (uavloc-replay --info FILE).
#
# Secured: every service authenticates with its kind's DDS Security identity, each container holding
# only its own key (and the health check's), read-only; make them once with
#   deploy/uavloc certs /path/keys     then    UAVLOC_KEYS=/path/keys docker-compose -f ... up
version: "2.4"

x-dds: &dds
  CYCLONEDDS_URI: >-
    file:///etc/uavloc/dds/container.xml,<Discovery><Peers><Peer address="172.30.77.10"/><Peer
    address="172.30.77.11"/><Peer address="172.30.77.12"/><Peer address="172.30.77.20"/><Peer
    address="172.30.77.21"/><Peer address="172.30.77.22"/><Peer address="172.30.77.23"/><Peer
    address="172.30.77.24"/></Peers></Discovery>
  UAVLOC_DDS_NET: 172.30.77.0
  UAVLOC_SECURITY_DIR: /etc/uavloc/security

x-service: &service
  image: uavloc:latest
  init: false          # every uavloc executable handles SIGTERM itself as PID 1
  stop_signal: SIGTERM
  stop_grace_period: 5s
  environment: *dds

x-healthcheck: &healthcheck
  interval: 5s
  timeout: 8s
  retries: 3
  start_period: 5s

services:
  field-sim:
    <<: *service
    hostname: field-sim
    restart: "no"      # exits 0 after landing
    command:
      - sh
      - -c
      - |
        uavloc-field-sim --seed "$${UAVLOC_SEED:-1}" --speed "$${UAVLOC_SPEED:-4}" --start-timeout 300 --uwb-mode shell \
          --mavlink-url udpout://gateway-mavlink:14550 --uwb-link /run/uwb0 & sim=$$!
        trap 'kill -TERM $$sim' TERM INT
        while [ ! -e /run/uwb0 ] && kill -0 $$sim 2>/dev/null; do sleep 0.1; done
        socat tcp-listen:4001,reuseaddr,fork file:/run/uwb0,raw,echo=0 & bridge=$$!
        wait $$sim; status=$$?
        kill $$bridge 2>/dev/null
        exit $$status
    environment:
      <<: *dds
      UAVLOC_SEED: ${UAVLOC_SEED:-1}
      UAVLOC_SPEED: ${UAVLOC_SPEED:-4}
    volumes:
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/field-sim:/etc/uavloc/security/field-sim:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
    networks:
      drone: {}
      radio: {ipv4_address: 172.30.77.10}

  gateway-mavlink:
    <<: *service
    hostname: gateway-mavlink
    restart: on-failure
    command: ["uavloc-gateway-mavlink", "--url", "udpin://0.0.0.0:14550"]
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "uavloc-health", "--kind", "gateway-mavlink", "--allow-degraded"]
    volumes:
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/gateway-mavlink:/etc/uavloc/security/gateway-mavlink:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
    networks:
      drone: {}
      radio: {ipv4_address: 172.30.77.11}

  gateway-uwb:
    <<: *service
    hostname: gateway-uwb
    restart: on-failure
    # socat makes the local serial device (a pty) and connects it to the simulated tag. Shell mode:
    # the tag streams every epoch, so "every range the tag emitted arrives" is exact; TLV polling
    # (auto's choice when the probe is answered in time) sees only the epochs it polls.
    command:
      - sh
      - -c
      - |
        socat pty,link=/run/uwb0,raw,echo=0 tcp:field-sim:4001,forever,interval=0.5 &
        exec uavloc-gateway-uwb --device /run/uwb0 --mode shell \
          --epoch-hz "$$(awk -v s="$${UAVLOC_SPEED:-4}" 'BEGIN { print 10 * s }')"
    environment:
      <<: *dds
      UAVLOC_SPEED: ${UAVLOC_SPEED:-4}  # the simulated PANS epochs come at 10 Hz x speed
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "uavloc-health", "--kind", "gateway-uwb", "--allow-degraded"]
    volumes:
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/gateway-uwb:/etc/uavloc/security/gateway-uwb:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
    networks:
      drone: {}
      radio: {ipv4_address: 172.30.77.12}

  survey:
    <<: *service
    hostname: survey
    restart: on-failure
    command: ["uavloc-survey"]
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "uavloc-health", "--kind", "survey"]
    volumes:
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/survey:/etc/uavloc/security/survey:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
    networks:
      station: {}
      radio: {ipv4_address: 172.30.77.20}

  # Two localizer shards split the GDs by a stable hash of gd_id; together they cover every GD
  # exactly once. A SIGKILLed shard comes back (restart: on-failure) and rebuilds from the
  # gateways' transient-local history.
  localizer-a:
    <<: *service
    hostname: localizer-a
    restart: on-failure
    command: ["uavloc-localizer", "--shard", "0/2", "--time-scale", "${UAVLOC_SPEED:-4}"]
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "uavloc-health", "--kind", "localizer"]
    volumes:
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/localizer:/etc/uavloc/security/localizer:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
    networks:
      station: {}
      radio: {ipv4_address: 172.30.77.21}

  localizer-b:
    <<: *service
    hostname: localizer-b
    restart: on-failure
    command: ["uavloc-localizer", "--shard", "1/2", "--time-scale", "${UAVLOC_SPEED:-4}"]
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "uavloc-health", "--kind", "localizer"]
    volumes:
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/localizer:/etc/uavloc/security/localizer:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
    networks:
      station: {}
      radio: {ipv4_address: 172.30.77.22}

  dashboard:
    <<: *service
    hostname: dashboard
    restart: "no"
    command: ["uavloc-dashboard", "--until-complete", "--timeout", "900", "--json", "/out/report.json"]
    volumes:
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/dashboard:/etc/uavloc/security/dashboard:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
      - ${UAVLOC_OUT:-./out}:/out
    depends_on:
      survey: {condition: service_healthy}
      localizer-a: {condition: service_healthy}
      localizer-b: {condition: service_healthy}
    networks:
      station: {}
      radio: {ipv4_address: 172.30.77.23}

  # Every sample of every topic into $UAVLOC_OUT/uavloc-<UTC start>.uavlog (the recorder's default
  # name, in its working directory). A restart after a crash starts a new file, so the crashed one
  # is kept (readable up to its last flushed record); the restarted recorder gets the whole flight
  # again from the gateways' transient-local history. SIGTERM (docker stop) closes the file cleanly.
  # It also holds the dashboard's identity: the container tests take snapshots with
  # `uavloc-dashboard --once` in it (both kinds only read).
  recorder:
    <<: *service
    hostname: recorder
    restart: on-failure
    working_dir: /out
    command: ["uavloc-recorder"]
    volumes:
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/recorder:/etc/uavloc/security/recorder:ro
      - ${UAVLOC_KEYS}/bus/dashboard:/etc/uavloc/security/dashboard:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
      - ${UAVLOC_OUT:-./out}:/out
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "uavloc-health", "--kind", "recorder"]
    networks:
      station: {}
      radio: {ipv4_address: 172.30.77.24}

networks:
  drone:
    ipam: {config: [{subnet: 172.30.76.0/24}]}
  radio:
    ipam: {config: [{subnet: 172.30.77.0/24}]}
  station:
    ipam: {config: [{subnet: 172.30.78.0/24}]}
