# Two hosts on one machine, for deploy/two-hosts.sh and tests/bench/chaos.sh
# --two-hosts (sourced; needs root and iproute2): the robot and the laptop
# as two network namespaces joined by a veth pair, multicast routed for DDS
# discovery. Each command run "on" a host also gets a private /dev/shm, so
# Fast DDS cannot use shared memory between them: every byte crosses the link.
#   net_up TAG      make them; sets NS_R NS_L VR VL NET (robot NET.1, laptop NET.2)
#   on_robot CMD... / on_laptop CMD...   run CMD there (ENGRAM_* from the caller's environment)
#   link_down / link_up                  cut the link at the laptop's end, and mend it
#   net_down        kill what runs in them and remove them (safe to call twice)

net_up() {  # TAG
  local tag=$1 pair ns dev
  NS_R="engram-robot-$tag" NS_L="engram-laptop-$tag"
  VR="er$tag" VL="el$tag"
  NET="10.$(( 200 + tag % 50 )).$(( (tag / 50) % 250 ))"
  ip netns add "$NS_R" && ip netns add "$NS_L" || { echo "two hosts: cannot make namespaces" >&2; return 1; }
  ip link add "$VR" type veth peer name "$VL" || { echo "two hosts: cannot make the veth pair" >&2; return 1; }
  ip link set "$VR" netns "$NS_R" && ip link set "$VL" netns "$NS_L" || return 1
  ip -n "$NS_R" addr add "$NET.1/24" dev "$VR" && ip -n "$NS_L" addr add "$NET.2/24" dev "$VL" || return 1
  for pair in "$NS_R:$VR" "$NS_L:$VL"; do
    ns=${pair%%:*} dev=${pair#*:}
    ip -n "$ns" link set lo up
    ip -n "$ns" link set "$dev" up
    ip -n "$ns" route add 224.0.0.0/4 dev "$dev"  # DDS discovery is multicast
  done
}

# A host: its namespace and a private /dev/shm (SHM_MB megabytes). With
# EXEC=exec (in a background job) $! is then CMD itself.
on_host() {  # NS SHM_MB CMD...
  local ns=$1 mb=$2
  shift 2
  ${EXEC:-} ip netns exec "$ns" unshare -m sh -c "mount -t tmpfs -o size=${mb}m tmpfs /dev/shm && exec \"\$@\"" sh "$@"
}
on_robot() { on_host "$NS_R" 256 "$@"; }
on_laptop() { on_host "$NS_L" 64 "$@"; }

link_down() { ip -n "$NS_L" link set "$VL" down; }
link_up() {
  ip -n "$NS_L" link set "$VL" up
  ip -n "$NS_L" route replace 224.0.0.0/4 dev "$VL"
}

net_down() {
  local ns p
  for ns in ${NS_R:-} ${NS_L:-}; do
    for p in $(ip netns pids "$ns" 2> /dev/null); do kill -KILL "$p" 2> /dev/null; done
    ip netns del "$ns" 2> /dev/null
  done
  [ -n "${VR:-}" ] && ip link del "$VR" 2> /dev/null
  true
}
