#!/usr/bin/env bash
# Makes everything DDS Security needs, in DIR (created; existing files are
# replaced):
#   ca.pem, ca.key.pem             a CA (EC prime256v1) that signs the
#                                  identities and the documents
#   governance.xml / .p7s          no unauthenticated participants, join
#                                  access control, topics encrypted
#   NAME.cert.pem, NAME.key.pem    one identity per component and the console
#   NAME.permissions.xml / .p7s    its grants, S/MIME signed by the CA
# Grants: camera publishes camera/*, clustering memory/*, planner planner/*,
# actuator actuator/* (and sim/pose in simulation), each its health/NAME;
# only console publishes hri/*;
# observer publishes nothing; bench publishes bench/* (engram-bench). Everyone
# may read everything. Without --robots, in any robot's partition.
#
# --robots A,B,...: also a folder DIR/A per robot with its four components'
# identities (and ca.pem, governance.p7s), granted to publish and read only
# in partition A (robot.name=A): robot A's identities cannot command robot
# B. The console (DIR/console.*) may command every robot named.
# --operator NAME:A+B (repeatable): an operator identity DIR/NAME.* that may
# command (publish hri/*) and watch only robots A and B.
# Usage: deploy/make-certs.sh DIR [--days N] [--robots A,B,...] [--operator NAME:A+B]...
# Then: --set dds.security_dir=DIR on each component (or ENGRAM_SECURITY_DIR=DIR),
#       engram-console --security-dir DIR ... on the laptop. With --robots:
#       ENGRAM_SECURITY_DIR=DIR/A on robot A.
# Copy to the robot: ca.pem, governance.p7s and the four components' files
# (with --robots, the folder DIR/A);
# to the laptop: ca.pem, governance.p7s and console.*. ca.key.pem stays with
# whoever issues identities.
set -euo pipefail
usage="usage: $0 DIR [--days N] [--robots A,B,...] [--operator NAME:A+B]..."
[ $# -ge 1 ] || { echo "$usage" >&2; exit 2; }
DIR=$1; shift
DAYS=365
ROBOTS=()
OPERATORS=()
robot_ok() { [[ $1 =~ ^[A-Za-z][A-Za-z0-9_]{0,62}$ ]] || { echo "$0: '$1' is not a robot name (letters, digits and _, a letter first)" >&2; exit 2; }; }
while [ $# -gt 0 ]; do
  case $1 in
    --days) DAYS=$2; shift 2 ;;
    --robots) IFS=, read -r -a ROBOTS <<< "$2"; for r in "${ROBOTS[@]}"; do robot_ok "$r"; done; shift 2 ;;
    --operator)
      [[ $2 == *:* ]] || { echo "$0: --operator NAME:ROBOT+ROBOT..., got '$2'" >&2; exit 2; }
      IFS=+ read -r -a rs <<< "${2#*:}"; for r in "${rs[@]}"; do robot_ok "$r"; done
      OPERATORS+=("$2"); shift 2 ;;
    *) echo "$0: unknown option $1" >&2; echo "$usage" >&2; exit 2 ;;
  esac
done
command -v openssl > /dev/null || { echo "$0: openssl is needed (apt-get install openssl)" >&2; exit 1; }
mkdir -p "$DIR"
cd "$DIR"
umask 077

cat > ca.cnf <<'EOF'
[req]
distinguished_name = dn
prompt = no
[dn]
CN = engram CA
O = engram
[ext]
basicConstraints = critical, CA:true
# digitalSignature: the CA also signs governance and permissions, and Fast DDS
# rejects those signatures without it (silently).
keyUsage = critical, digitalSignature, keyCertSign, cRLSign
subjectKeyIdentifier = hash
EOF
openssl ecparam -name prime256v1 -genkey -noout -out ca.key.pem 2> /dev/null
openssl req -new -x509 -sha256 -key ca.key.pem -out ca.pem -days "$DAYS" -config ca.cnf -extensions ext

cat > id.cnf <<'EOF'
[ext]
basicConstraints = CA:false
keyUsage = critical, digitalSignature, keyAgreement
EOF

# Validity of the grants, in local time as Fast DDS 2.9 reads it.
NOT_BEFORE=$(date -d '-1 day' +%Y-%m-%dT%H:%M:%S)
NOT_AFTER=$(date -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)

sign() {  # FILE.xml -> FILE.p7s, S/MIME with the signer certificate embedded
  openssl smime -sign -text -in "$1.xml" -out "$1.p7s" -signer ca.pem -inkey ca.key.pem
}

cat > governance.xml <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign governance

partitions() {  # A,B,... -> <partitions><partition>A</partition>...</partitions>
  local out="<partitions>" p
  IFS=, read -r -a ps <<< "$1"
  for p in "${ps[@]}"; do out="$out<partition>$p</partition>"; done
  echo "$out</partitions>"
}

identity() {  # FILE_STEM PARTITIONS PUBLISH_PATTERN...: an identity whose grants hold in PARTITIONS (A,B or *)
  local name=$1 parts=$2; shift 2
  local cn=${name//\//.}  # robot A's planner: A/planner, CN A.planner
  openssl ecparam -name prime256v1 -genkey -noout -out "$name.key.pem" 2> /dev/null
  openssl req -new -sha256 -key "$name.key.pem" -subj "/C=ES/O=engram/CN=$cn" -out "$name.csr" 2> /dev/null
  openssl x509 -req -sha256 -in "$name.csr" -CA ca.pem -CAkey ca.key.pem -CAcreateserial -days "$DAYS" \
    -extfile id.cnf -extensions ext -out "$name.cert.pem" 2> /dev/null
  rm -f "$name.csr"
  # Fast DDS compares the subject in RFC 2253 order (CN first).
  local subject
  subject=$(openssl x509 -in "$name.cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  local publish="" part
  part=$(partitions "$parts")
  if [ $# -gt 0 ]; then
    publish="        <publish><topics>"
    for t in "$@"; do publish="$publish<topic>$t</topic>"; done
    publish="$publish</topics>$part</publish>"
  fi
  cat > "$name.permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <permissions>
    <grant name="$cn">
      <subject_name>$subject</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
$publish
        <subscribe><topics><topic>*</topic></topics>$part</subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign "$name.permissions"
}

robot_identities() {  # STEM_PREFIX PARTITIONS: the four components
  identity "${1}camera" "$2" 'camera/*' 'health/camera'
  identity "${1}clustering" "$2" 'memory/*' 'health/clustering'
  identity "${1}planner" "$2" 'planner/*' 'health/planner'
  identity "${1}actuator" "$2" 'actuator/*' 'sim/pose' 'health/actuator'  # sim/pose: the simulated body's true pose
}

robot_identities "" '*'
ALL='*'
[ ${#ROBOTS[@]} -gt 0 ] && ALL=$(IFS=,; echo "${ROBOTS[*]}")
identity console "$ALL" 'hri/*'
identity observer '*'
identity bench '*' 'bench/*'  # engram-bench dds-hop --secure
for r in "${ROBOTS[@]}"; do
  mkdir -p "$r"
  robot_identities "$r/" "$r"
  cp ca.pem governance.p7s "$r/"
done
for o in "${OPERATORS[@]}"; do
  rs=${o#*:}
  identity "${o%%:*}" "${rs//+/,}" 'hri/*'
done
rm -f ca.srl ca.cnf id.cnf
chmod 644 ./*.pem ./*.p7s ./*.xml
chmod 600 ./*.key.pem
for r in "${ROBOTS[@]}"; do chmod 644 "$r"/*.pem "$r"/*.p7s "$r"/*.xml; chmod 600 "$r"/*.key.pem; done
echo "DDS Security files in $(pwd): CA, governance, identities camera clustering planner actuator console observer bench" \
  "${OPERATORS[@]%%:*}" "${ROBOTS[@]/#/robot folder }"
