#!/usr/bin/env bash
# Retrieve time of a CT study from an archive over C-GET, C-MOVE and WADO-RS (DICOMweb), against
# reading the same study from a folder. Starts its own Orthanc on loopback (ports and
# storage of its own, its DICOMweb plugin, stopped at the end), makes an N-slice series from the
# shared Philips phantom (its 28 slices repeated along z, each instance with UIDs of its own),
# uploads it over REST, then times
#   folder   clearview-render --dicom FOLDER --info
#   C-GET    clearview-render --pacs ... --study UID --info          (a fresh store each run)
#   C-MOVE   clearview-render --pacs ... --study UID --move-port N --info
#   WADO-RS  clearview-render --dicomweb URL --study UID --info  (Orthanc's DICOMweb plugin)
#   getscu   DCMTK's own C-GET client on the same archive (the archive's share of the time)
#   curl     the same WADO-RS GET by curl into /dev/null (the service's share over DICOMweb)
# and prints a table; the target: our C-GET retrieve within 1.5x of getscu's.
#   bash scripts/bench-archive.sh [BUILD_DIR] [SLICES]     (defaults: build/release 141)
# Writes BUILD_DIR/bench-archive.json.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build/release}
SLICES=${2:-141}
R=$BUILD/app/clearview-render
SRC=../shared/data/ct/philips-phantom-5mm
[ -x "$R" ] || { echo "bench-archive: build $R first" >&2; exit 2; }
if [ ! -x /usr/sbin/Orthanc ] || [ ! -f /usr/share/orthanc/plugins/libOrthancDicomWeb.so ]; then
    echo "bench-archive: Debian's orthanc and orthanc-dicomweb are not installed" >&2
    exit 2
fi
for tool in dcmodify dcmdump getscu curl; do
    command -v $tool >/dev/null || { echo "bench-archive: $tool is missing" >&2; exit 2; }
done

T=$(mktemp -d)
ORTHANC_PID=
cleanup() {
    [ -n "$ORTHANC_PID" ] && kill "$ORTHANC_PID" 2>/dev/null && wait "$ORTHANC_PID" 2>/dev/null
    rm -rf "$T"
}
trap cleanup EXIT

# The N-slice series.
uid() { echo "2.25.$(od -An -N8 -tu8 /dev/urandom | tr -d ' ')$((RANDOM % 9 + 1))"; }
STUDY=$(uid); SERIES=$(uid)
mkdir -p "$T/series"
mapfile -t FILES < <(for f in "$SRC"/*; do
    [ "$(basename "$f")" = DIRFILE ] || echo "$f"
done | sort)
IPP=$(dcmdump +P ImagePositionPatient "${FILES[0]}" | sed 's/.*\[\(.*\)\].*/\1/')
X=${IPP%%\\*}; REST=${IPP#*\\}; Y=${REST%%\\*}; Z=${REST#*\\}
for ((i = 0; i < SLICES; i++)); do
    f=$T/series/$(printf '%04d' "$i").dcm
    cp "${FILES[i % ${#FILES[@]}]}" "$f"
    z=$(awk -v z="$Z" -v i="$i" 'BEGIN { printf "%.2f", z - 5 * i }')
    dcmodify -nb -gin -m "(0020,000d)=$STUDY" -m "(0020,000e)=$SERIES" \
        -m "(0020,0032)=$X\\$Y\\$z" -m "(0020,1041)=$z" -m "(0020,0013)=$((i + 1))" "$f" >/dev/null
done
MB=$(du -sm "$T/series" | cut -f1)

# Orthanc on loopback.
port() { shuf -i 20000-60000 -n 1; }
DICOM=$(port); HTTP=$(port); MOVE=$(port)
mkdir -p "$T/orthanc"
cat >"$T/orthanc.json" <<EOF
{ "Name": "bench", "StorageDirectory": "$T/orthanc", "IndexDirectory": "$T/orthanc",
  "DicomAet": "BENCHPACS", "DicomPort": $DICOM, "HttpPort": $HTTP, "RemoteAccessAllowed": false,
  "AuthenticationEnabled": false, "SaveJobs": false,
  "Plugins": ["/usr/share/orthanc/plugins/libOrthancDicomWeb.so"],
  "DicomWeb": { "Enable": true, "Root": "/dicom-web/" },
  "DicomModalities": { "clearview": ["CLEARVIEW", "127.0.0.1", $MOVE] } }
EOF
/usr/sbin/Orthanc "$T/orthanc.json" >"$T/orthanc.log" 2>&1 &
ORTHANC_PID=$!
for _ in $(seq 200); do
    curl -sf "http://127.0.0.1:$HTTP/system" >/dev/null && break
    sleep 0.05
done
for f in "$T"/series/*.dcm; do
    curl -sf -X POST --data-binary @"$f" "http://127.0.0.1:$HTTP/instances" >/dev/null
done
PACS=BENCHPACS@127.0.0.1:$DICOM
WEB=http://127.0.0.1:$HTTP/dicom-web

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
retrieved() { sed -n 's/.* in \([0-9.]*\) s .*/\1/p' "$1" | head -1; }

t0=$(now); "$R" --dicom "$T/series" --info >/dev/null 2>&1; FOLDER=$(elapsed "$t0" "$(now)")
t0=$(now)
"$R" --pacs "$PACS" --store "$T/store-get" --study "$STUDY" --info >/dev/null 2>"$T/get.err"
GET_RUN=$(elapsed "$t0" "$(now)"); GET=$(retrieved "$T/get.err")
t0=$(now); "$R" --pacs "$PACS" --store "$T/store-move" --study "$STUDY" --move-port "$MOVE" --info \
    >/dev/null 2>"$T/move.err"
MOVE_RUN=$(elapsed "$t0" "$(now)"); MOVE_S=$(retrieved "$T/move.err")
t0=$(now); "$R" --pacs "$PACS" --store "$T/store-get" --study "$STUDY" --info >/dev/null 2>&1
STORE=$(elapsed "$t0" "$(now)")
t0=$(now); "$R" --dicomweb "$WEB" --store "$T/store-web" --study "$STUDY" --info \
    >/dev/null 2>"$T/web.err"
WADO_RUN=$(elapsed "$t0" "$(now)"); WADO=$(retrieved "$T/web.err")
if ! grep -q "over WADO-RS" "$T/web.err"; then
    echo "bench-archive: the WADO-RS retrieve failed: $(cat "$T/web.err")" >&2
    exit 3
fi
t0=$(now)
curl -sf -o /dev/null -H 'Accept: multipart/related; type="application/dicom"; transfer-syntax=*' \
    "$WEB/studies/$STUDY"
CURL_S=$(elapsed "$t0" "$(now)")
mkdir -p "$T/getscu"
t0=$(now)
getscu -aet CLEARVIEW -aec BENCHPACS -k QueryRetrieveLevel=STUDY -k StudyInstanceUID="$STUDY" \
    -od "$T/getscu" 127.0.0.1 "$DICOM" >/dev/null 2>&1
GETSCU=$(elapsed "$t0" "$(now)")

RATIO=$(awk -v a="$GET" -v b="$GETSCU" 'BEGIN { printf "%.2f", a / b }')
VERDICT=$(awk -v r="$RATIO" 'BEGIN { print (r <= 1.5 ? "holds" : "MISSED") }')
printf '%-44s %8s\n' "archive retrieve, $SLICES slices ($MB MB), loopback" seconds
printf '%-44s %8s\n' "--info on the folder (read)" "$FOLDER"
printf '%-44s %8s\n' "C-GET retrieve (run with --info: $GET_RUN)" "$GET"
printf '%-44s %8s\n' "C-MOVE retrieve (run with --info: $MOVE_RUN)" "$MOVE_S"
printf '%-44s %8s\n' "WADO-RS retrieve (run with --info: $WADO_RUN)" "$WADO"
printf '%-44s %8s\n' "--study again, from the store (--info)" "$STORE"
printf '%-44s %8s\n' "DCMTK getscu, same archive" "$GETSCU"
printf '%-44s %8s\n' "curl WADO-RS GET to /dev/null, same archive" "$CURL_S"
echo "C-GET / getscu = $RATIO (target <= 1.5): $VERDICT"
echo "WADO-RS / curl = $(awk -v a="$WADO" -v b="$CURL_S" 'BEGIN { printf "%.2f", a / b }')"
cat >"$BUILD/bench-archive.json" <<EOF
{"slices": $SLICES, "megabytes": $MB, "folder_info_s": $FOLDER, "cget_s": $GET,
 "cget_run_s": $GET_RUN, "cmove_s": $MOVE_S, "cmove_run_s": $MOVE_RUN, "wado_rs_s": $WADO,
 "wado_rs_run_s": $WADO_RUN, "store_info_s": $STORE, "getscu_s": $GETSCU, "curl_wado_s": $CURL_S,
 "cget_over_getscu": $RATIO, "target": 1.5, "verdict": "$VERDICT"}
EOF
