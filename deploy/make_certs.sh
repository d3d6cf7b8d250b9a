#!/bin/sh
# Makes the PEM files for mspddp-server's TLS with openssl (deploy/README.md walks through it):
#   ca.pem, ca.key          a private CA (keep ca.key off the cluster: it signs new certificates)
#   server.pem, server.key  the server's certificate, for every SERVER_NAME and 127.0.0.1
#   client.pem, client.key  a client certificate (mutual TLS), CN $MSPDDP_CLIENT_CN
# P-256 keys, valid $MSPDDP_CERT_DAYS days (default 365). Files are created mode 0600.
# Usage: deploy/make_certs.sh DIR [SERVER_NAME...]
#   default names: the Kubernetes Service's (mspddp-planner[.mspddp[.svc[.cluster.local]]]) and
#   localhost. The client's tests (client/python/tests) make their certificates with this script.
set -eu
if [ $# -lt 1 ]; then
  echo "usage: $0 DIR [SERVER_NAME...]" >&2
  exit 2
fi
dir=$1
shift
if [ $# -eq 0 ]; then
  set -- mspddp-planner mspddp-planner.mspddp mspddp-planner.mspddp.svc \
    mspddp-planner.mspddp.svc.cluster.local localhost
fi
days=${MSPDDP_CERT_DAYS:-365}
client_cn=${MSPDDP_CLIENT_CN:-ground-station}
san="subjectAltName=IP:127.0.0.1"
for name in "$@"; do
  san="$san,DNS:$name"
done
mkdir -p "$dir"
cd "$dir"
umask 077

newkey() {  # openssl req options for a new P-256 key without a passphrase
  openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes "$@"
}
sign() {  # name, extensions file: name.csr -> name.pem, signed by the CA
  openssl x509 -req -days "$days" -in "$1.csr" -CA ca.pem -CAkey ca.key -CAcreateserial \
    -out "$1.pem" -extfile "$2"
}

newkey -x509 -days "$days" -subj "/CN=mspddp-planner CA" -keyout ca.key -out ca.pem \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign"
printf '%s\nextendedKeyUsage=serverAuth\nbasicConstraints=CA:FALSE\n' "$san" > server.ext
printf 'extendedKeyUsage=clientAuth\nbasicConstraints=CA:FALSE\n' > client.ext
newkey -subj "/CN=$1" -keyout server.key -out server.csr
sign server server.ext
newkey -subj "/CN=$client_cn" -keyout client.key -out client.csr
sign client client.ext
rm -f server.csr client.csr server.ext client.ext ca.srl
echo "make_certs: ca.pem server.pem server.key client.pem client.key in $PWD (server names: $*)"
