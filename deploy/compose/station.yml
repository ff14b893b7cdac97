# The real field station, station side: the ground-station laptop. Survey, localizer and the
# dashboard on the host's network; DDS unicast peers: the drone's Raspberry Pi.
#
#   deploy/uavloc certs $PWD/keys     # once: the station's CAs and one identity per service kind
#   UAVLOC_KEYS=$PWD/keys UAVLOC_DDS_NET=192.168.10.0 UAVLOC_DRONE_HOST=192.168.10.3 UAVLOC_CONFIG=$PWD/site.pbtxt \
#   docker-compose -f deploy/compose/station.yml up -d
#   docker-compose -f deploy/compose/station.yml run --rm dashboard     # the live view
#
# The final report and the recording land in $UAVLOC_OUT (default ./out).
version: "2.4"

x-env: &env
  CYCLONEDDS_URI: >-
    file:///etc/uavloc/dds/container.xml,<Discovery><Peers><Peer address="127.0.0.1"/><Peer
    address="$${UAVLOC_DRONE_HOST}"/></Peers></Discovery>
  UAVLOC_DDS_NET: ${UAVLOC_DDS_NET:?set UAVLOC_DDS_NET to the radio network address, e.g. 192.168.10.0}
  UAVLOC_DRONE_HOST: ${UAVLOC_DRONE_HOST:?set UAVLOC_DRONE_HOST to the drone's address}
  # Set (non-empty) when a site config is mounted: the commands then pass --config.
  UAVLOC_CONFIG: ${UAVLOC_CONFIG:-}
  # DDS Security, always (docs/security.md): each service's kind identity from the keys mounted
  # read-only below (a container holds only its own key and the health check's).
  UAVLOC_SECURITY_DIR: /etc/uavloc/security

x-service: &service
  image: uavloc:latest
  network_mode: host
  restart: unless-stopped
  stop_signal: SIGTERM
  stop_grace_period: 5s
  environment: *env
  volumes:
    - ${UAVLOC_CONFIG:-/dev/null}:/etc/uavloc/site.pbtxt:ro
    - ${UAVLOC_OUT:-./out}:/out

services:
  survey:
    <<: *service
    command: ["sh", "-c", "exec uavloc-survey $${UAVLOC_CONFIG:+--config /etc/uavloc/site.pbtxt}"]
    healthcheck:
      test: ["CMD", "uavloc-health", "--kind", "survey"]
      interval: 10s
      timeout: 8s
    volumes:
      - ${UAVLOC_CONFIG:-/dev/null}:/etc/uavloc/site.pbtxt:ro
      - ${UAVLOC_OUT:-./out}:/out
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/survey:/etc/uavloc/security/survey:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro

  localizer:
    <<: *service
    command: ["sh", "-c", "exec uavloc-localizer $${UAVLOC_CONFIG:+--config /etc/uavloc/site.pbtxt}"]
    healthcheck:
      test: ["CMD", "uavloc-health", "--kind", "localizer"]
      interval: 10s
      timeout: 8s
    volumes:
      - ${UAVLOC_CONFIG:-/dev/null}:/etc/uavloc/site.pbtxt:ro
      - ${UAVLOC_OUT:-./out}:/out
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/localizer:/etc/uavloc/security/localizer:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro

  # Every topic into $UAVLOC_OUT/uavloc-<UTC start>.uavlog, a new file per start (replay it later
  # with uavloc-replay; `uavloc-replay --info FILE` says what it holds).
  recorder:
    <<: *service
    working_dir: /out
    command: ["sh", "-c", "exec uavloc-recorder $${UAVLOC_CONFIG:+--config /etc/uavloc/site.pbtxt}"]
    healthcheck:
      test: ["CMD", "uavloc-health", "--kind", "recorder"]
      interval: 10s
      timeout: 8s
    volumes:
      - ${UAVLOC_CONFIG:-/dev/null}:/etc/uavloc/site.pbtxt:ro
      - ${UAVLOC_OUT:-./out}:/out
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/recorder:/etc/uavloc/security/recorder:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro

  dashboard:
    <<: *service
    restart: "no"
    tty: true
    stdin_open: true
    command: ["sh", "-c", "exec uavloc-dashboard $${UAVLOC_CONFIG:+--config /etc/uavloc/site.pbtxt} --json /out/report.json"]
    volumes:
      - ${UAVLOC_CONFIG:-/dev/null}:/etc/uavloc/site.pbtxt:ro
      - ${UAVLOC_OUT:-./out}:/out
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/dashboard:/etc/uavloc/security/dashboard:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro
