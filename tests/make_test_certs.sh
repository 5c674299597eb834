#!/usr/bin/env bash
# Makes throwaway TLS certificates for tests and local trials of ikd's TLS
# flags: never use them for anything real.
#
#   tests/make_test_certs.sh DIR
#
# DIR/ca.pem               test CA
# DIR/server.pem,.key      signed by ca.pem for localhost, 127.0.0.1, ::1
# DIR/client.pem,.key      client certificate signed by ca.pem
# DIR/other-ca.pem         an unrelated CA
# DIR/other-client.pem,.key  client certificate signed by other-ca.pem
# (plus the CAs' keys). EC P-256 keys, valid for 2 days.
set -euo pipefail

if (($# != 1)); then
  echo "usage: $0 DIR" >&2
  exit 2
fi
dir=$1
mkdir -p "$dir"
cd "$dir"
days=2

key() { openssl ecparam -name prime256v1 -genkey -noout -out "$1" 2>/dev/null; }

ca() {  # NAME SUBJECT
  key "$1.key"
  openssl req -x509 -new -key "$1.key" -subj "$2" -days "$days" \
    -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign" -out "$1.pem"
}

leaf() {  # NAME SUBJECT CA EXTENSIONS
  key "$1.key"
  openssl req -new -key "$1.key" -subj "$2" -out "$1.csr"
  printf '%s\n' "$4" >"$1.ext"
  openssl x509 -req -in "$1.csr" -CA "$3.pem" -CAkey "$3.key" \
    -CAcreateserial -days "$days" -extfile "$1.ext" -out "$1.pem" 2>/dev/null
  rm -f "$1.csr" "$1.ext"
}

ca ca "/CN=ikd test CA"
ca other-ca "/CN=ikd other test CA"
leaf server "/CN=localhost" ca \
  "subjectAltName=DNS:localhost,IP:127.0.0.1,IP:::1
extendedKeyUsage=serverAuth
keyUsage=critical,digitalSignature"
leaf client "/CN=ikd test client" ca \
  "extendedKeyUsage=clientAuth
keyUsage=critical,digitalSignature"
leaf other-client "/CN=ikd other test client" other-ca \
  "extendedKeyUsage=clientAuth
keyUsage=critical,digitalSignature"
rm -f ./*.srl
