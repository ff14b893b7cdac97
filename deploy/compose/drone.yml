# The real field station, drone side: runs on the drone's Raspberry Pi (same Debian release as the
# image; build the images there or `docker save | ssh pi docker load`). The gateways use the host's
# network (the radio / Wi-Fi link to the station) and the real devices:
#
#   UAVLOC_UWB_DEVICE=/dev/serial/by-id/usb-SEGGER_J-Link_000760000000-if00 \
#   UAVLOC_MAVLINK_URL=serial:///dev/ttyAMA0:921600 \
#   UAVLOC_KEYS=$PWD/keys \        # deploy/uavloc certs, at the station; copy bus/ without ca/ here
#   UAVLOC_DDS_NET=192.168.10.0 UAVLOC_STATION_HOST=192.168.10.2 \
#   docker-compose -f deploy/compose/drone.yml up -d
#
# UAVLOC_DDS_NET: network address (host part zero) of the interface DDS must use;
# UAVLOC_STATION_HOST: the station laptop's address on it (unicast discovery peer).
# UAVLOC_CONFIG: the station config, mounted read-only (default: the image's paper testbed).
version: "2.4"

x-env: &env
  # Cyclone expands ${UAVLOC_STATION_HOST} itself, from the container's environment.
  CYCLONEDDS_URI: >-
    file:///etc/uavloc/dds/container.xml,<Discovery><Peers><Peer address="127.0.0.1"/><Peer
    address="$${UAVLOC_STATION_HOST}"/></Peers></Discovery>
  UAVLOC_DDS_NET: ${UAVLOC_DDS_NET:?set UAVLOC_DDS_NET to the radio network address, e.g. 192.168.10.0}
  UAVLOC_STATION_HOST: ${UAVLOC_STATION_HOST:?set UAVLOC_STATION_HOST to the station laptop address}
  # Set (non-empty) when a site config is mounted: the commands then pass --config.
  UAVLOC_CONFIG: ${UAVLOC_CONFIG:-}
  # DDS Security, always (docs/security.md): the kind's identity from the keys mounted below.
  UAVLOC_SECURITY_DIR: /etc/uavloc/security

x-service: &service
  image: uavloc:latest
  network_mode: host
  restart: unless-stopped
  stop_signal: SIGTERM
  stop_grace_period: 5s
  volumes:
    - ${UAVLOC_CONFIG:-/dev/null}:/etc/uavloc/site.pbtxt:ro

services:
  gateway-mavlink:
    <<: *service
    command: ["sh", "-c", "exec uavloc-gateway-mavlink --url \"$${UAVLOC_MAVLINK_URL}\" $${UAVLOC_CONFIG:+--config /etc/uavloc/site.pbtxt}"]
    environment:
      <<: *env
      UAVLOC_MAVLINK_URL: ${UAVLOC_MAVLINK_URL:-udpin://0.0.0.0:14550}
    devices:
      - ${UAVLOC_MAVLINK_DEVICE:-/dev/null}:${UAVLOC_MAVLINK_DEVICE:-/dev/null}
    healthcheck:
      test: ["CMD", "uavloc-health", "--kind", "gateway-mavlink", "--allow-degraded"]
      interval: 10s
      timeout: 8s
    volumes:
      - ${UAVLOC_CONFIG:-/dev/null}:/etc/uavloc/site.pbtxt:ro
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/gateway-mavlink:/etc/uavloc/security/gateway-mavlink:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro

  gateway-uwb:
    <<: *service
    command: ["sh", "-c", "exec uavloc-gateway-uwb --device /dev/ttyUWB0 $${UAVLOC_CONFIG:+--config /etc/uavloc/site.pbtxt}"]
    environment: *env
    devices:
      - ${UAVLOC_UWB_DEVICE:-/dev/ttyACM0}:/dev/ttyUWB0
    healthcheck:
      test: ["CMD", "uavloc-health", "--kind", "gateway-uwb", "--allow-degraded"]
      interval: 10s
      timeout: 8s
    volumes:
      - ${UAVLOC_CONFIG:-/dev/null}:/etc/uavloc/site.pbtxt:ro
      - ${UAVLOC_KEYS:?set UAVLOC_KEYS to the key directory made by deploy/uavloc certs}/bus/identity_ca.pem:/etc/uavloc/security/identity_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/permissions_ca.pem:/etc/uavloc/security/permissions_ca.pem:ro
      - ${UAVLOC_KEYS}/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro
      - ${UAVLOC_KEYS}/bus/gateway-uwb:/etc/uavloc/security/gateway-uwb:ro
      - ${UAVLOC_KEYS}/bus/health:/etc/uavloc/security/health:ro

