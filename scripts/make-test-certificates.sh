#!/usr/bin/env bash
# Makes the certificates for tests and the demo, with Debian's openssl:
#   ca.pem / ca.key                 a test CA ("vlp test CA")
#   server.pem / server.key         the server's, for localhost, 127.0.0.1 and ::1 (subjectAltName), from ca
#   client.pem / client.key         a client certificate (robots, vlp-admin), from ca
#   other-ca.pem / other-ca.key     a second CA, which signed nothing above (a "wrong CA" for tests)
#   other-client.pem / .key         a client certificate from other-ca (refused by a server trusting ca)
# into DIR (made if missing). EC P-256 keys: a TLS handshake then costs the
# server ~0.1 ms of CPU, not the ~1 ms of RSA-2048.
#
#   scripts/make-test-certificates.sh DIR
#
# Idempotent: a DIR whose certificates are all there and valid for at least
# another day is left as it is. These are test certificates (the CA's key
# lies beside them): they go into the build tree or a demo's data folder,
# never into the repository or onto a real network.
set -euo pipefail

[ $# -eq 1 ] || { echo "usage: $0 DIR" >&2; exit 2; }
dir=$1
mkdir -p "$dir"
cd "$dir"

files=(ca.pem ca.key server.pem server.key client.pem client.key other-ca.pem other-ca.key other-client.pem other-client.key)
fresh=1
for f in "${files[@]}"; do [ -s "$f" ] || fresh=0; done
if [ $fresh -eq 1 ]; then
  for c in ca.pem server.pem client.pem other-ca.pem other-client.pem; do
    openssl x509 -in "$c" -noout -checkend 86400 >/dev/null 2>&1 || fresh=0
  done
fi
[ $fresh -eq 1 ] && exit 0

umask 077  # the keys are readable by their owner only
days=3650
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

new_ca() {  # name, common name
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -keyout "$1.key" -out "$1.pem" \
    -days $days -subj "/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" 2>/dev/null
}

new_leaf() {  # name, CA name, common name, extensions
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -keyout "$1.key" -out "$tmp/$1.csr" \
    -subj "/CN=$3" 2>/dev/null
  printf '%b' "$4" >"$tmp/$1.ext"
  openssl x509 -req -in "$tmp/$1.csr" -CA "$2.pem" -CAkey "$2.key" -set_serial "0x$(openssl rand -hex 16)" \
    -days $days -out "$1.pem" -extfile "$tmp/$1.ext" 2>/dev/null
}

new_ca ca "vlp test CA"
new_ca other-ca "vlp other test CA"
new_leaf server ca localhost \
  "basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature\nextendedKeyUsage=serverAuth\nsubjectAltName=DNS:localhost,IP:127.0.0.1,IP:::1\n"
client_ext="basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature\nextendedKeyUsage=clientAuth\n"
new_leaf client ca vlp-test-client "$client_ext"
new_leaf other-client other-ca vlp-other-test-client "$client_ext"
chmod 644 ./*.pem
echo "make-test-certificates: CA, server (localhost, 127.0.0.1, ::1) and client certificates in $PWD"
