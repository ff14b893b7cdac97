#!/usr/bin/env bash
# Builds uavloc's container images without any registry:
#   uavloc-base:<hash>  a Debian bookworm minbase root filesystem made here with debootstrap from the
#                       Debian mirror the host's apt already uses (read from its sources at run time),
#                       with the runtime libraries of the uavloc executables, then `docker import`;
#   uavloc:latest       the base plus every uavloc executable from the host build (same release).
# Incremental: the base is rebuilt only when its package list changes (the tag is its hash);
# the runtime image is a docker build whose layer cache skips unchanged binaries.
#
# usage: build.sh BIN_DIR
set -euo pipefail

BIN="${1:?usage: build.sh BIN_DIR}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
log() { printf '\033[1m[images]\033[0m %s\n' "$*" >&2; }
die() { printf '[images] error: %s\n' "$*" >&2; exit 1; }

command -v docker >/dev/null || die "docker is not installed"
docker info >/dev/null 2>&1 || die "the docker engine is not running (docker info failed)"

# The Debian mirror apt uses on this host: the first non-security URI of its sources.
mirror() {
  local m=""
  if compgen -G "/etc/apt/sources.list.d/*.sources" >/dev/null; then
    m=$(awk '/^URIs:/{for(i=2;i<=NF;i++) if ($i !~ /security/) {print $i; exit}}' /etc/apt/sources.list.d/*.sources)
  fi
  if [ -z "$m" ] && [ -f /etc/apt/sources.list ]; then
    m=$(awk '$1=="deb" && $0 !~ /security/ {for(i=2;i<=NF;i++) if ($i ~ /^(http|https|file):/) {print $i; exit}}' /etc/apt/sources.list)
  fi
  [ -n "$m" ] || die "cannot find the Debian mirror in the host's apt sources"
  echo "$m"
}

# Runtime packages: the Debian packages that own the shared libraries the executables link, plus
# socat (serial-over-TCP bridge for the simulated tag) and tini-free basics.
runtime_packages() {
  local libs
  libs=$(ldd "$BIN"/uavloc-* | awk '/=>/ {print $3}' | sort -u)
  for f in $libs; do
    dpkg -S "/usr$(realpath "$f" | sed 's|^/usr||')" 2>/dev/null | cut -d: -f1
  done | sort -u
  printf '%s\n' socat procps ca-certificates
}

[ -x "$BIN/uavloc-localizer" ] || die "no uavloc executables in $BIN (build first: deploy/uavloc build)"
PACKAGES=$(runtime_packages | sort -u | tr '\n' ',' | sed 's/,$//')
RELEASE=$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")
TAG=$(printf '%s %s' "$RELEASE" "$PACKAGES" | sha256sum | cut -c1-12)
BASE="uavloc-base:$TAG"

if docker image inspect "$BASE" >/dev/null 2>&1; then
  log "base image $BASE is up to date"
else
  command -v debootstrap >/dev/null || die "debootstrap is not installed (deploy/uavloc images installs it)"
  MIRROR=$(mirror)
  WORK=$(mktemp -d /tmp/uavloc-rootfs.XXXXXX)
  trap 'rm -rf "$WORK"' EXIT
  log "debootstrap $RELEASE (minbase + $PACKAGES) from $MIRROR"
  debootstrap --variant=minbase --include="$PACKAGES" "$RELEASE" "$WORK/rootfs" "$MIRROR" >"$WORK/debootstrap.log" 2>&1 ||
    { tail -20 "$WORK/debootstrap.log" >&2; die "debootstrap failed"; }
  # Smaller and reproducible: no apt lists, caches, docs.
  rm -rf "$WORK/rootfs/var/cache/apt/archives/"*.deb "$WORK/rootfs/var/lib/apt/lists/"* \
         "$WORK/rootfs/usr/share/doc" "$WORK/rootfs/usr/share/man" "$WORK/rootfs/usr/share/locale"
  log "docker import -> $BASE"
  tar -C "$WORK/rootfs" -c . | docker import -c 'ENV LANG=C.UTF-8' -c 'CMD ["/bin/bash"]' - "$BASE" >/dev/null
  rm -rf "$WORK"
  trap - EXIT
fi

CTX=$(mktemp -d /tmp/uavloc-image.XXXXXX)
trap 'rm -rf "$CTX"' EXIT
mkdir -p "$CTX/bin" "$CTX/etc"
cp -p "$BIN"/uavloc-* "$CTX/bin/"
strip --strip-debug "$CTX"/bin/* 2>/dev/null || true  # debug info stays in the host build
cp -rp "$ROOT/deploy/config" "$CTX/etc/config"
cp -rp "$ROOT/deploy/compose/dds" "$CTX/etc/dds"
cat >"$CTX/Dockerfile" <<DOCKERFILE
FROM $BASE
COPY etc/ /etc/uavloc/
COPY bin/ /usr/local/bin/
ENV CYCLONEDDS_URI=file:///etc/uavloc/dds/container.xml
STOPSIGNAL SIGTERM
DOCKERFILE
log "docker build -> uavloc:latest (from $BASE)"
docker build -q -t uavloc:latest "$CTX" >/dev/null
log "images: $(docker image ls --format '{{.Repository}}:{{.Tag}} {{.Size}}' | grep -E '^uavloc' | tr '\n' ' ')"
